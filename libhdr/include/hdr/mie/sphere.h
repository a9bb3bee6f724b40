// SPDX-License-Identifier: MIT
#pragma once

/// Lorenz–Mie scattering by one homogeneous sphere, in a non-absorbing or an absorbing host.
///
/// Use this for: the Mie coefficients a_n, b_n, the efficiencies Q_ext, Q_sca, Q_abs, Q_back,
/// the asymmetry parameter g, the amplitudes S1(θ), S2(θ) and the phase function p(θ) of a
/// sphere of size parameter x and relative index m, or of a physical sphere (radius,
/// wavelength, particle and host indices). Not for: non-spherical or coated particles, or
/// for averaging over sizes and wavelengths (see hdr/mie/bulk.h).
///
/// ## Sign convention (read this first)
/// Time dependence exp(−iωt), as in Bohren & Huffman, "Absorption and Scattering of Light by
/// Small Particles" (Wiley 1983; B&H below): a refractive index is m = n + iκ with κ ≥ 0 for
/// an absorbing material, the outgoing Riccati–Bessel function is ξ_n(z) = ψ_n(z) − iχ_n(z)
/// = z h_n^(1)(z) (B&H eq. 4.50 and §4.8: ψ_n = z j_n, χ_n = −z y_n), and S1, S2 are B&H's
/// (eqs. 4.74). Codes that use exp(+iωt) (Wiscombe's MIEV0, miepython: m = n − iκ) get the
/// complex conjugates of our a_n, b_n, S1 and S2; efficiencies and g are the same. Convert at
/// the boundary: pass std::conj(m) of such a code's index.
///
/// ## Absorbing host
/// With a host of complex index n_med = n' + in'' (n'' ≥ 0), the size parameter
/// x = 2π r n_med/λ is complex and the efficiencies follow Frisvad, Christensen & Jensen,
/// "Computing the scattering properties of participating media using Lorenz-Mie theory",
/// ACM TOG 26(3), article 60, 2007 (Frisvad below), §3, written in x (cross-checked against the
/// authors' published LorenzMie.cpp):
///   Q_ext = Re( (2/x²) Σ (2n+1)(a_n + b_n) ),
///   Q_sca = (2/|x|²) e^(−α) / γ · Σ (2n+1)(|a_n|² + |b_n|²),   α = 2 Im x = 4π r n''/λ,
///   γ = 2(1 + (α − 1) e^α)/α² (γ = 1 for α = 0),
/// each relative to the geometric cross section π r². They reduce to B&H eqs. 4.61–4.62 for
/// real x. Q_ext (and Q_abs = Q_ext − Q_sca) may be negative when the particle absorbs less
/// than the host it displaces; nothing is clamped. Q_back and g use the far-field sums
/// (B&H eqs. 4.82 and §4.5 with |x|²), and the phase function is normalised by the far-field
/// scattering sum, so that ∫ p dω = 1 also in an absorbing host.
///
/// ## Numerics
/// Number of terms N = ⌈|x| + 4.3 |x|^(1/3) + 1⌉ (the form used by Frisvad, §4, after
/// Wiscombe 1980). D_n(mx) = ψ_n'(mx)/ψ_n(mx) by downward recurrence (Wiscombe, "Improved Mie
/// scattering algorithms", Appl. Opt. 19:1505, 1980, eq. 18; B&H eq. 4.89) started at
/// N_start = max(N, 1.1 |mx|) + 15 with D = 0, which keeps weakly absorbing large spheres
/// accurate (Du, "Note on the computation of Mie coefficients", Appl. Opt. 43:1951, 2004,
/// discusses why the start must exceed |mx|; B&H's max(N, |mx|) + 15 leaves relative errors
/// of 5e-5 in Q_sca at m = 1.33, x = 100 — see bench/bench_mie.cpp's BHMIE column). ψ_n(x)
/// by Miller's downward recurrence for all n (upward recurrence of this minimal solution
/// loses all digits above n ≈ |x|; at x = 1e-3 it spoils a_2 and g), normalised with sin x
/// or cos x. ξ_n(x) = x h_n^(1)(x) by upward recurrence from ξ_0 = −i e^(ix) (dominant
/// solution) when Im x > 1, where ψ − iχ would cancel; otherwise ξ_n = ψ_n − iχ_n with χ_n
/// upward (dominant). a_n, b_n from B&H eq. 4.88.
/// S1, S2 by π_n, τ_n upward recurrence (B&H eqs. 4.47). Accuracy (tests/mie): relative error ≤
/// 1e-6 on efficiencies and g, ≤ 1e-5 on S1/S2, for 1e-3 ≤ x ≤ 1e4 and |m| from 0.75 to |10+10i|.
///
/// ## Limits (errors, never hangs or NaN)
/// kMinSizeParameter ≤ |x| ≤ kMaxSizeParameter, |m x| ≤ kMaxMx, Im x ≤ kMaxImX, Im(m x) ≥ 0,
/// Im x ≥ 0 (no gain media), all finite, m ≠ 0. kMaxImX = 20: a_n grows like e^(2 Im x) in
/// an absorbing host, and Frisvad's C_ext (which has no attenuation factor) with it; beyond
/// that the far-field quantities have no practical meaning (the host absorbs e^(−40) across
/// the sphere), so it is an error rather than an absurd number. The cost is O(N + |mx|) time and
/// O(N) memory (the time and memory of one sphere at x = 1e6: docs/measurements.md #15).

#include <complex>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/error.h"

namespace hdr::mie {

using Complex = std::complex<double>;

inline constexpr double kMinSizeParameter = 1e-8;  ///< smallest |x| accepted
inline constexpr double kMaxSizeParameter = 1e6;   ///< largest |x| accepted
inline constexpr double kMaxMx = 2e7;              ///< largest |m x| accepted
inline constexpr double kMaxImX = 20.0;            ///< largest Im x (host absorption) accepted

/// Number of terms of the Mie series for size parameter magnitude |x|:
/// N = ⌈|x| + 4.3 |x|^(1/3) + 1⌉ (Frisvad §4). At least 1.
int number_of_terms(double abs_x);

/// Scattering amplitudes at one angle (B&H eqs. 4.74, exp(−iωt) convention).
struct Amplitude {
    double theta_deg = 0.0;  ///< scattering angle, degrees in [0, 180]
    Complex s1;              ///< S1(θ), dimensionless
    Complex s2;              ///< S2(θ), dimensionless
};

/// Efficiencies (dimensionless, relative to π r²) and asymmetry of one sphere.
struct SphereResult {
    Complex x;         ///< size parameter 2π r n_med / λ (complex for an absorbing host)
    Complex m;         ///< relative index n_particle / n_med
    int n_terms = 0;   ///< N, terms of the series used
    double q_ext = 0;  ///< extinction efficiency (may be < 0 in an absorbing host)
    double q_sca = 0;  ///< scattering efficiency (≥ 0)
    double q_abs = 0;  ///< q_ext − q_sca
    double q_back = 0;  ///< backscattering efficiency, B&H eq. 4.82: |Σ(2n+1)(−1)^n(a_n−b_n)|²/|x|²
    double g = 0;                       ///< asymmetry parameter ⟨cos θ⟩, in [−1, 1]
    std::vector<Amplitude> amplitudes;  ///< S1, S2 at the requested angles, in request order

    std::string to_string() const;
};

/// A physical sphere: indices and sizes. Lengths in µm (wavelength in vacuum).
struct PhysicalSphere {
    Complex n_medium{1.0, 0.0};    ///< host index n + iκ, κ ≥ 0
    Complex n_particle{1.5, 0.0};  ///< particle index n + iκ, κ ≥ 0
    double radius_um = 0.5;        ///< sphere radius, µm, > 0
    double wavelength_um = 0.55;   ///< vacuum wavelength, µm, > 0

    /// Checks finiteness, positivity and Im ≥ 0 of both indices; the size-parameter limits
    /// are checked by compute_sphere.
    Result<void> validate() const;
    Complex size_parameter() const;  ///< x = 2π r n_med / λ
    Complex relative_index() const;  ///< m = n_particle / n_medium
};

/// Result for a physical sphere: the efficiencies plus cross sections in µm².
struct PhysicalResult {
    SphereResult sphere;
    double c_ext = 0;   ///< extinction cross section, µm² (Frisvad's C_t; may be < 0)
    double c_sca = 0;   ///< scattering cross section, µm² (Frisvad's C_s)
    double c_abs = 0;   ///< c_ext − c_sca, µm²
    double c_back = 0;  ///< backscattering cross section, µm²
};

/// Mie efficiencies, g and (optionally) S1/S2 at `angles_deg` (each in [0, 180]) for a sphere
/// of relative index m (n + iκ) and size parameter x (real, or complex for an absorbing
/// host). Errors (kInvalidArgument) for inputs outside the limits above, naming the value.
/// Thread-safe (uses its own buffers); for many spheres, MieSolver avoids reallocation.
Result<SphereResult> compute_sphere(Complex m, Complex x, std::span<const double> angles_deg = {});

/// The same for a physical sphere; x = 2π r n_med/λ, m = n_particle/n_medium.
Result<PhysicalResult> compute_sphere(const PhysicalSphere& sphere,
                                      std::span<const double> angles_deg = {});

/// Reusable Mie solver: keeps its coefficient and recurrence buffers between calls, so that
/// integrating over thousands of radii allocates nothing. Not thread-safe: use one per
/// thread. Typical use:
///     MieSolver s;  if (auto r = s.solve(m, x); r.ok()) { q = s.efficiencies(); ... }
class MieSolver {
public:
    /// Computes a_n, b_n for (m, x). Errors as compute_sphere. After an error the solver
    /// holds no coefficients (n_terms() == 0).
    Result<void> solve(Complex m, Complex x);

    /// Efficiencies and g of the last solve (no amplitudes). Cost O(N).
    SphereResult efficiencies() const;

    /// S1(θ), S2(θ) at μ = cos θ (μ in [−1, 1]); cost O(N).
    Amplitude amplitude(double cos_theta) const;

    /// Phase function at μ = cos θ, sr⁻¹: p(θ) = (|S1|² + |S2|²)/(2|k|² C_sca) (Frisvad §3)
    /// with the far-field C_sca = (2π/|k|²) Σ(2n+1)(|a_n|²+|b_n|²), i.e.
    /// p = (|S1|² + |S2|²) / (4π Σ(2n+1)(|a_n|²+|b_n|²)), so that ∫ p dω = 1 exactly.
    double phase(double cos_theta) const;

    /// Phase function at many μ into `out` (same size as `cos_theta`), sr⁻¹.
    void phase(std::span<const double> cos_theta, std::span<double> out) const;

    /// Σ (2n+1)(|a_n|² + |b_n|²), the far-field scattering sum (dimensionless).
    double scattering_sum() const { return sca_sum_; }

    int n_terms() const { return static_cast<int>(a_.size()); }

    std::span<const Complex> a() const { return a_; }  ///< a_1 … a_N (index n−1)

    std::span<const Complex> b() const { return b_; }  ///< b_1 … b_N (index n−1)

    Complex x() const { return x_; }

    Complex m() const { return m_; }

private:
    Complex m_{1.0, 0.0};
    Complex x_{0.0, 0.0};
    double sca_sum_ = 0.0;
    double asym_sum_ = 0.0;
    Complex ext_sum_{0.0, 0.0};
    Complex back_sum_{0.0, 0.0};
    std::vector<Complex> a_, b_;
    // Workspaces: D_n(mx) and ψ_n(x), real or complex depending on m and x.
    std::vector<Complex> d_c_, psi_c_;
    std::vector<double> d_r_, psi_r_;
};

}  // namespace hdr::mie
