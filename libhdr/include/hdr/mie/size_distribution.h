// SPDX-License-Identifier: MIT
#pragma once

/// Particle size distributions and their discretisation into radius nodes for integrating
/// Mie cross sections over sizes.
///
/// Use this for: monodisperse, log-normal (by number, or by volume-to-surface radius r_vs and
/// standard deviation c_s as in Frisvad et al. 2007 §5), power-law, tabulated (continuous
/// pdf) and discrete (binned) size distributions, scaled to a volume fraction or a number
/// density. Not for: shape distributions.
///
/// Units: radii in µm, number densities in particles per µm³, pdfs in µm⁻¹.
///
/// ## Integration over r (ripple structure)
/// Continuous distributions are integrated with the composite trapezoid rule on a uniform
/// radius grid whose step in size parameter, Δx = k Δr with k = 2π Re(n_med)/λ, is at most
/// QuadratureOptions::max_dx (default 0.1). Mie cross sections oscillate in x with the
/// interference period ≈ π/(Re m − 1) (≥ 6 for the indices of interest, so ≥ 60 nodes per
/// period) and carry narrow resonance ripples of width ≪ Δx; a grid that does not correlate
/// with the ripple spacing samples those without bias, and their share of a distribution
/// integral is small. For distributions that vanish smoothly at both ends (log-normal) the
/// trapezoid rule converges faster than any power of Δx (milk fat against a 16 times finer
/// step, tests/mie/bulk_test.cpp: the errors at the default and a coarse step are in
/// docs/measurements.md #15). Distributions with hard cut-offs (power law, tabulated)
/// converge as Δx². Every node carries a second weight for the nested rule of step 2Δr
/// (every other node), so the bulk code reports |I(Δr) − I(2Δr)|/|I(Δr)| as an error
/// estimate at no extra cost; it bounds the actual error of I(Δr) in the tests (for Δx²
/// convergence, Richardson's argument makes it three times the actual error).
///
/// ## Normalisation
/// The number density of a continuous distribution scaled to a volume fraction v is set so
/// that the discrete sum Σ N_i (4π/3) r_i³ equals v exactly on its own nodes (the discrete
/// normalisation of Frisvad's implementation, see media-models.md), for the fine and the
/// coarse rule separately.

#include <string>
#include <vector>

#include "hdr/core/error.h"

namespace hdr::mie {

/// One quadrature node: a radius and the number of particles per µm³ it stands for (the
/// quadrature weight times the number density). `coarse_number_density` is the node's weight
/// in the nested rule of twice the step (0 on nodes that rule skips); for discrete and
/// monodisperse distributions it equals number_density.
struct RadiusNode {
    double radius_um = 0.0;
    double number_density = 0.0;         ///< particles per µm³
    double coarse_number_density = 0.0;  ///< particles per µm³, nested coarse rule
};

/// What the weights of SizeDistribution::discrete mean.
enum class BinWeight {
    kNumber,  ///< weight_i ∝ number of particles in bin i
    kVolume,  ///< weight_i ∝ particle volume in bin i (Frisvad's discrete normalisation)
};

/// How much of a particle type there is.
struct Concentration {
    enum class Kind { kVolumeFraction, kNumberDensity };
    Kind kind = Kind::kVolumeFraction;
    double value = 0.0;  ///< volume fraction in [0, 1], or particles per µm³ (≥ 0)

    static Concentration volume_fraction(double v) { return {Kind::kVolumeFraction, v}; }

    static Concentration number_density(double per_um3) { return {Kind::kNumberDensity, per_um3}; }

    Result<void> validate() const;
};

/// Options of the radius quadrature for continuous distributions.
struct QuadratureOptions {
    double max_dx = 0.1;     ///< largest step in size parameter Re(k) Δr
    int min_nodes = 65;      ///< at least this many nodes on the support (odd: nested rule)
    int max_nodes = 400001;  ///< error (kInvalidArgument) if the support needs more
    Result<void> validate() const;
};

/// A number size distribution n(r). Value type; cheap to copy except for tabulated/discrete.
class SizeDistribution {
public:
    enum class Kind { kMonodisperse, kLogNormal, kPowerLaw, kTabulated, kDiscrete };

    /// Log-normal supports are cut at α ± kLogNormalSigmas β in ln r (a tail mass of
    /// ~2e-9 of the number, ~1e-6 of the volume for β ≤ 0.6), and at the optional bounds.
    static constexpr double kLogNormalSigmas = 6.0;

    /// All particles of radius r (µm, > 0).
    static Result<SizeDistribution> monodisperse(double radius_um);

    /// ln r ~ Normal(α, β²) by number (r in µm; β > 0): n(r) = exp(−(ln r − α)²/(2β²)) /
    /// (r β √(2π)), optionally truncated to [r_min, r_max] (0 and +inf: no bounds).
    static Result<SizeDistribution> log_normal(double alpha,
                                               double beta,
                                               double r_min_um = 0.0,
                                               double r_max_um = 0.0);

    /// Log-normal given by volume-to-surface radius r_vs and standard deviation c_s (µm) as
    /// in Frisvad et al. 2007 §5 (after Walstra): β² = ln(c_s²/r_vs² + 1),
    /// α = ln r_vs − β²/2, i.e. the log-normal of mean r_vs and standard deviation c_s.
    static Result<SizeDistribution> log_normal_vs(double r_vs_um,
                                                  double c_s_um,
                                                  double r_min_um = 0.0,
                                                  double r_max_um = 0.0);

    /// n(r) ∝ r^(−exponent) on [r_min, r_max] (0 < r_min < r_max, µm; any finite exponent).
    static Result<SizeDistribution> power_law(double exponent, double r_min_um, double r_max_um);

    /// A continuous number pdf given at increasing radii (µm, > 0), piecewise linear between
    /// them and zero outside; values ≥ 0, not all zero, any scale (normalised here).
    static Result<SizeDistribution> tabulated(std::vector<double> radii_um,
                                              std::vector<double> pdf);

    /// Discrete bins: particles only at the given radii (µm, > 0, any order), with relative
    /// weights (≥ 0, not all 0) meaning number or volume shares. Frisvad's milk model is
    /// discrete(bin centres, pdf(r_i), BinWeight::kVolume).
    static Result<SizeDistribution> discrete(std::vector<double> radii_um,
                                             std::vector<double> weights,
                                             BinWeight weight);

    Kind kind() const { return kind_; }

    /// Normalised number pdf (µm⁻¹) of continuous kinds; 0 for monodisperse/discrete.
    double pdf(double r_um) const;

    double r_min() const { return r_min_; }  ///< support lower end, µm

    double r_max() const { return r_max_; }  ///< support upper end, µm

    /// Quadrature nodes for wavenumber k = 2π Re(n_med)/λ (µm⁻¹, > 0) carrying the
    /// concentration. Errors if the support needs more than options.max_nodes nodes.
    Result<std::vector<RadiusNode>> discretize(const Concentration& concentration,
                                               double k_per_um,
                                               const QuadratureOptions& options = {}) const;

    std::string to_string() const;

private:
    Kind kind_ = Kind::kMonodisperse;
    double alpha_ = 0.0, beta_ = 1.0;      // log-normal
    double exponent_ = 0.0;                // power law
    double r_min_ = 0.5, r_max_ = 0.5;     // default: monodisperse 0.5 µm
    double norm_ = 1.0;                    // pdf normalisation on the support
    std::vector<double> radii_, weights_;  // tabulated / discrete
    BinWeight bin_weight_ = BinWeight::kNumber;
};

}  // namespace hdr::mie
