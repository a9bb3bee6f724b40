// SPDX-License-Identifier: MIT
#pragma once

/// Phase functions for the medium renderer: Henyey–Greenstein and tabulated (e.g. Mie) ones,
/// each with exact importance sampling.
///
/// Use this for: the angular distribution of single scattering in a homogeneous medium.
/// Not for: computing Mie phase functions (that is hdr/mie; `TabulatedPhase` consumes its
/// tables).
///
/// Conventions: μ = cos θ is the cosine between the direction of travel before and after
/// scattering (μ = 1 is forward). p is normalised over the sphere, ∫ p dω = 2π ∫ p(μ) dμ = 1,
/// units 1/sr. `sample(u)` returns μ distributed with density 2π p(μ).

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hdr/core/error.h"
#include "hdr/mie/phase_table.h"

namespace hdr::render {

/// Henyey & Greenstein 1941, "Diffuse radiation in the galaxy", ApJ 93: 70-83, eq. 1:
/// p(μ) = (1 − g²) / (4π (1 + g² − 2gμ)^{3/2}), with mean cosine g in (−1, 1).
struct HenyeyGreenstein {
    float g = 0.0f;

    float eval(float mu) const;
    /// Inverse of the HG cumulative distribution in μ (e.g. pbrt-v3 §15.2.3, written for the
    /// direction-of-travel convention used here). u in [0, 1).
    float sample(float u) const;
};

/// A phase function tabulated on a grid of μ covering [−1, 1], piecewise linear in μ between
/// nodes, as Mitsuba's `tabphase` (which interpolates linearly in μ too). Sampling inverts the
/// piecewise-quadratic CDF exactly, so pdf == eval with no approximation beyond the table.
/// Immutable after construction; thread-safe to share.
class TabulatedPhase {
public:
    /// Builds from nodes `mu` (strictly increasing, first −1, last 1) and values `p` >= 0
    /// (any scale: renormalised so that ∫ p dω = 1). Errors (kInvalidArgument): sizes differ or
    /// < 2, non-increasing grid, grid not spanning [−1, 1], negative, non-finite or all-zero p.
    static Result<TabulatedPhase> from_cosines(std::span<const double> mu,
                                               std::span<const double> p);
    /// Builds from scattering angles θ (radians, strictly increasing from 0 to π) and p(θ)
    /// per steradian; the same checks.
    static Result<TabulatedPhase> from_angles(std::span<const double> theta_rad,
                                              std::span<const double> p);

    /// The same piecewise-linear-in-μ model as a Mie table (hdr/mie/phase_table.h).
    static Result<TabulatedPhase> from_mie(const mie::PhaseTable& table);

    float eval(float mu) const;
    /// μ with density 2π p(μ), u in [0, 1).
    float sample(float u) const;
    /// Mean cosine ⟨μ⟩ of the (renormalised, interpolated) table, computed exactly.
    double mean_cosine() const;

    /// δ-M truncation of the forward peak (Wiscombe 1977, J. Atmos. Sci. 34: 1408, eq. 2:
    /// p = f δ(forward) + (1 − f) p*): the table's values are clipped at the level c at which
    /// the clipped mass is 1 − f (so the part removed is the top of the forward peak, within
    /// the few nodes of smallest θ where p > c), and renormalised. For Mie's diffraction peak
    /// (milk fat: ~half the scattering within θ < 3°) the removed part lies at μ ≈ 1, so it
    /// acts as unscattered light. The same nodes are kept (a PhaseTableSet still applies).
    /// `f` in [0, 0.99]; kInvalidArgument otherwise.
    Result<TabulatedPhase> truncated(double f) const;

    size_t size() const { return mu_.size(); }

    /// The nodes μ_i (increasing, −1 … 1) and the normalised values p_i there (sr⁻¹).
    std::span<const double> nodes() const { return mu_; }

    std::span<const double> values() const { return p_; }

private:
    // Double precision: Mie tables resolve θ ~ 1e-6 rad near the forward peak, where float μ
    // nodes would coincide (float spacing at μ = 1 is 6e-8, i.e. θ ~ 3.5e-4).
    std::vector<double> mu_;
    std::vector<double> p_;      // normalised: 2π ∫ p dμ = 1
    std::vector<double> cdf_;    // cdf_[i] = 2π ∫_{-1}^{mu_[i]} p dμ
    std::vector<int> guide_;     // guide_[k]: first bin whose cdf_ end exceeds k / guide size
    std::vector<int> mu_guide_;  // mu_guide_[k]: the bin holding μ = −1 + 2k / its size
};

/// Several tabulated phase functions on one shared μ grid (a medium's Mie tables per grid
/// wavelength, all computed on the same θ grid), laid out for the renderer's inner loop:
/// - `locate(μ)` finds the grid interval of μ once, in O(1) on average: a guide over the
///   variable q = 1 − ((1 − μ)/2)^{1/4}, which is nearly linear in the node index for grids
///   dense at θ → 0 (θ_j ∝ j², hdr/mie/phase_table.h: ((1 − μ)/2)^{1/4} = sin(θ/2)^{1/2}
///   ≈ (θ/2)^{1/2} ∝ j), narrows the search to a few nodes;
/// - `eval(table, loc)` is then a lerp in that interval for any table (values interleaved
///   by node, so the tables a path needs share cache lines);
/// - `sample(table, …)` picks an interval in O(1) with Walker's alias method (Walker 1977,
///   "An efficient method for generating discrete random variables with general
///   distributions", ACM TOMS 3(3); Vose 1991's stable construction) and inverts the linear
///   density inside it exactly, as TabulatedPhase::sample does.
/// The model is each TabulatedPhase's (piecewise linear in μ) with values rounded to float;
/// sample() draws exactly from the density eval() returns (both use the same float values;
/// the interval masses are their exact trapezoids, renormalised).
/// Immutable after construction; thread-safe to share.
class PhaseTableSet {
public:
    /// Errors (kInvalidArgument): no tables, or tables whose μ nodes differ.
    static Result<PhaseTableSet> create(std::span<const TabulatedPhase> tables);

    /// μ's interval: node index i (μ_i <= μ <= μ_{i+1}) and weight f of node i + 1.
    struct Location {
        int i = 0;
        float f = 0.0f;
    };

    Location locate(float mu) const;

    float eval(int table, Location loc) const {
        const float* a = &p_[static_cast<size_t>(loc.i) * tables_ + table];
        return a[0] + loc.f * (a[tables_] - a[0]);
    }

    /// μ with density 2π eval(table, locate(μ)); u1, u2, u3 independent uniforms in [0, 1).
    /// `loc` (optional) receives the sample's interval and weight, computed from the sample in
    /// double precision before it is rounded to float (so no second lookup is needed).
    float sample(int table, float u1, float u2, float u3, Location* loc = nullptr) const;

    size_t tables() const { return tables_; }

    size_t nodes() const { return mu_.size(); }

private:
    size_t tables_ = 0;
    std::vector<double> mu_;  // shared nodes, increasing
    std::vector<float> p_;    // p_[i * tables_ + k]: table k at node i, sr⁻¹
    std::vector<int> guide_;  // guide_[b]: first interval that may hold q in bucket b

    struct AliasSlot {
        float keep;  // keep interval j if u2 < keep,
        int other;   // else take this one
    };

    std::vector<AliasSlot> alias_;  // [k * intervals + j] (one cache line per draw)
};

/// A unit vector at angle acos(mu) from unit `dir`, rotated by azimuth 2π u about it.
Eigen::Vector3f direction_from_cosine(const Eigen::Vector3f& dir, float mu, float u);

/// An orthonormal basis (t, b) completing unit `n` (Duff et al. 2017, "Building an
/// orthonormal basis, revisited", JCGT 6(1), listing 3).
void orthonormal_basis(const Eigen::Vector3f& n, Eigen::Vector3f* t, Eigen::Vector3f* b);

}  // namespace hdr::render
