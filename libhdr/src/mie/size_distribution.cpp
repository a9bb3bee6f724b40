// SPDX-License-Identifier: MIT
#include "hdr/mie/size_distribution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "mie/errors_impl.h"

namespace hdr::mie {
namespace {

using detail::bad;
using detail::num;

bool positive_finite(double v) {
    return std::isfinite(v) && v > 0.0;
}

double sphere_volume(double r) {
    return (4.0 * M_PI / 3.0) * r * r * r;
}

// Standard normal CDF.
double phi(double z) {
    return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

Result<void> check_bounds(double r_min, double r_max) {
    if (!(std::isfinite(r_min) && r_min >= 0.0) || !(r_max >= 0.0) || std::isnan(r_max)) {
        return bad("size distribution bounds [" + num(r_min) + ", " + num(r_max) +
                   "] µm: must be finite and ≥ 0 (0 for r_max means unbounded)");
    }
    if (r_max > 0.0 && r_max <= r_min) {
        return bad("size distribution bounds [" + num(r_min) + ", " + num(r_max) +
                   "] µm: r_max must exceed r_min");
    }
    return {};
}

}  // namespace

Result<void> Concentration::validate() const {
    if (kind == Kind::kVolumeFraction) {
        if (!(std::isfinite(value) && value >= 0.0 && value <= 1.0)) {
            return bad("volume fraction " + num(value) + ": must be in [0, 1]");
        }
    } else if (!(std::isfinite(value) && value >= 0.0)) {
        return bad("number density " + num(value) + " per µm³: must be finite and ≥ 0");
    }
    return {};
}

Result<void> QuadratureOptions::validate() const {
    if (!positive_finite(max_dx)) {
        return bad("quadrature max_dx " + num(max_dx) + ": must be finite and > 0");
    }
    if (min_nodes < 3 || max_nodes < min_nodes) {
        return bad("quadrature nodes: need 3 ≤ min_nodes (" + std::to_string(min_nodes) +
                   ") ≤ max_nodes (" + std::to_string(max_nodes) + ")");
    }
    return {};
}

Result<SizeDistribution> SizeDistribution::monodisperse(double radius_um) {
    if (!positive_finite(radius_um)) {
        return bad("monodisperse radius " + num(radius_um) + " µm: must be finite and > 0");
    }
    SizeDistribution d;
    d.kind_ = Kind::kMonodisperse;
    d.r_min_ = d.r_max_ = radius_um;
    return d;
}

Result<SizeDistribution> SizeDistribution::log_normal(double alpha,
                                                      double beta,
                                                      double r_min_um,
                                                      double r_max_um) {
    if (!std::isfinite(alpha) || !positive_finite(beta)) {
        return bad("log-normal α = " + num(alpha) + ", β = " + num(beta) +
                   ": need finite α and β > 0");
    }
    HDR_RETURN_IF_ERROR(check_bounds(r_min_um, r_max_um));
    SizeDistribution d;
    d.kind_ = Kind::kLogNormal;
    d.alpha_ = alpha;
    d.beta_ = beta;
    const double lo = std::exp(alpha - kLogNormalSigmas * beta);
    const double hi = std::exp(alpha + kLogNormalSigmas * beta);
    d.r_min_ = std::max(lo, r_min_um);
    d.r_max_ = r_max_um > 0.0 ? std::min(hi, r_max_um) : hi;
    if (!(d.r_max_ > d.r_min_) || !std::isfinite(d.r_max_) || !(d.r_min_ > 0.0)) {
        return bad("log-normal α = " + num(alpha) + ", β = " + num(beta) + " on [" + num(r_min_um) +
                   ", " + num(r_max_um) + "] µm: empty or unrepresentable support");
    }
    const double mass =
        phi((std::log(d.r_max_) - alpha) / beta) - phi((std::log(d.r_min_) - alpha) / beta);
    if (!(mass > 1e-12)) {
        return bad("log-normal α = " + num(alpha) + ", β = " + num(beta) +
                   ": bounds exclude (almost) all particles");
    }
    d.norm_ = 1.0 / mass;
    return d;
}

Result<SizeDistribution> SizeDistribution::log_normal_vs(double r_vs_um,
                                                         double c_s_um,
                                                         double r_min_um,
                                                         double r_max_um) {
    if (!positive_finite(r_vs_um) || !positive_finite(c_s_um)) {
        return bad("log-normal r_vs = " + num(r_vs_um) + " µm, c_s = " + num(c_s_um) +
                   " µm: both must be finite and > 0");
    }
    // Frisvad et al. 2007 §5: β² = ln(c_s²/r_vs² + 1), α = ln r_vs − β²/2.
    const double beta2 = std::log1p((c_s_um * c_s_um) / (r_vs_um * r_vs_um));
    return log_normal(std::log(r_vs_um) - 0.5 * beta2, std::sqrt(beta2), r_min_um, r_max_um);
}

Result<SizeDistribution> SizeDistribution::power_law(double exponent,
                                                     double r_min_um,
                                                     double r_max_um) {
    if (!std::isfinite(exponent)) {
        return bad("power-law exponent " + num(exponent) + ": must be finite");
    }
    if (!positive_finite(r_min_um) || !positive_finite(r_max_um) || !(r_max_um > r_min_um)) {
        return bad("power-law bounds [" + num(r_min_um) + ", " + num(r_max_um) +
                   "] µm: need 0 < r_min < r_max");
    }
    SizeDistribution d;
    d.kind_ = Kind::kPowerLaw;
    d.exponent_ = exponent;
    d.r_min_ = r_min_um;
    d.r_max_ = r_max_um;
    // ∫ r^(−p) dr on [a, b]; log form at p = 1.
    const double q = 1.0 - exponent;
    const double mass = std::abs(q) < 1e-12 ? std::log(r_max_um / r_min_um)
                                            : (std::pow(r_max_um, q) - std::pow(r_min_um, q)) / q;
    if (!positive_finite(mass)) {
        return bad("power-law exponent " + num(exponent) + " on [" + num(r_min_um) + ", " +
                   num(r_max_um) + "] µm: normalisation overflows");
    }
    d.norm_ = 1.0 / mass;
    return d;
}

Result<SizeDistribution> SizeDistribution::tabulated(std::vector<double> radii_um,
                                                     std::vector<double> pdf) {
    if (radii_um.size() < 2 || radii_um.size() != pdf.size()) {
        return bad("tabulated size distribution: need ≥ 2 radii and as many pdf values (got " +
                   std::to_string(radii_um.size()) + " and " + std::to_string(pdf.size()) + ")");
    }
    double mass = 0.0;
    for (size_t i = 0; i < radii_um.size(); ++i) {
        if (!positive_finite(radii_um[i]) || (i > 0 && !(radii_um[i] > radii_um[i - 1]))) {
            return bad("tabulated size distribution: radius #" + std::to_string(i) + " = " +
                       num(radii_um[i]) + " µm: radii must be > 0 and strictly increasing");
        }
        if (!(std::isfinite(pdf[i]) && pdf[i] >= 0.0)) {
            return bad("tabulated size distribution: pdf #" + std::to_string(i) + " = " +
                       num(pdf[i]) + ": must be finite and ≥ 0");
        }
        if (i > 0) {
            mass += 0.5 * (pdf[i] + pdf[i - 1]) * (radii_um[i] - radii_um[i - 1]);
        }
    }
    if (!(mass > 0.0)) {
        return bad("tabulated size distribution: pdf integrates to 0");
    }
    SizeDistribution d;
    d.kind_ = Kind::kTabulated;
    d.r_min_ = radii_um.front();
    d.r_max_ = radii_um.back();
    d.norm_ = 1.0 / mass;
    d.radii_ = std::move(radii_um);
    d.weights_ = std::move(pdf);
    return d;
}

Result<SizeDistribution> SizeDistribution::discrete(std::vector<double> radii_um,
                                                    std::vector<double> weights,
                                                    BinWeight weight) {
    if (radii_um.empty() || radii_um.size() != weights.size()) {
        return bad("discrete size distribution: need ≥ 1 radius and as many weights (got " +
                   std::to_string(radii_um.size()) + " and " + std::to_string(weights.size()) +
                   ")");
    }
    double total = 0.0;
    for (size_t i = 0; i < radii_um.size(); ++i) {
        if (!positive_finite(radii_um[i])) {
            return bad("discrete size distribution: radius #" + std::to_string(i) + " = " +
                       num(radii_um[i]) + " µm: must be finite and > 0");
        }
        if (!(std::isfinite(weights[i]) && weights[i] >= 0.0)) {
            return bad("discrete size distribution: weight #" + std::to_string(i) + " = " +
                       num(weights[i]) + ": must be finite and ≥ 0");
        }
        total += weights[i];
    }
    if (!(total > 0.0)) {
        return bad("discrete size distribution: all weights are 0");
    }
    SizeDistribution d;
    d.kind_ = Kind::kDiscrete;
    d.r_min_ = *std::min_element(radii_um.begin(), radii_um.end());
    d.r_max_ = *std::max_element(radii_um.begin(), radii_um.end());
    d.radii_ = std::move(radii_um);
    d.weights_ = std::move(weights);
    d.bin_weight_ = weight;
    return d;
}

double SizeDistribution::pdf(double r) const {
    if (!(r >= r_min_ && r <= r_max_) || r <= 0.0) {
        return 0.0;
    }
    switch (kind_) {
        case Kind::kLogNormal: {
            const double z = (std::log(r) - alpha_) / beta_;
            return norm_ * std::exp(-0.5 * z * z) / (r * beta_ * std::sqrt(2.0 * M_PI));
        }
        case Kind::kPowerLaw:
            return norm_ * std::pow(r, -exponent_);
        case Kind::kTabulated: {
            const auto it = std::upper_bound(radii_.begin(), radii_.end(), r);
            if (it == radii_.end()) {
                return norm_ * weights_.back();
            }
            const size_t i = static_cast<size_t>(it - radii_.begin());
            const double t = (r - radii_[i - 1]) / (radii_[i] - radii_[i - 1]);
            return norm_ * ((1.0 - t) * weights_[i - 1] + t * weights_[i]);
        }
        case Kind::kMonodisperse:
        case Kind::kDiscrete:
            return 0.0;
    }
    return 0.0;
}

Result<std::vector<RadiusNode>> SizeDistribution::discretize(
    const Concentration& concentration, double k_per_um, const QuadratureOptions& options) const {
    HDR_RETURN_IF_ERROR(concentration.validate());
    HDR_RETURN_IF_ERROR(options.validate());
    if (!positive_finite(k_per_um)) {
        return bad("wavenumber " + num(k_per_um) + " per µm: must be finite and > 0");
    }
    std::vector<RadiusNode> nodes;
    // Scales both rules so that Σ N (number density) or Σ N v (volume fraction) is exact on
    // the nodes (Frisvad's discrete normalisation, media-models.md).
    auto normalise = [&]() {
        double fine = 0.0, coarse = 0.0;
        for (const auto& n : nodes) {
            const double per = concentration.kind == Concentration::Kind::kVolumeFraction
                                   ? sphere_volume(n.radius_um)
                                   : 1.0;
            fine += n.number_density * per;
            coarse += n.coarse_number_density * per;
        }
        const double f = fine > 0.0 ? concentration.value / fine : 0.0;
        const double c = coarse > 0.0 ? concentration.value / coarse : 0.0;
        for (auto& n : nodes) {
            n.number_density *= f;
            n.coarse_number_density *= c;
        }
    };

    if (kind_ == Kind::kMonodisperse || kind_ == Kind::kDiscrete) {
        if (kind_ == Kind::kMonodisperse) {
            nodes.push_back({r_min_, 1.0, 1.0});
        } else {
            for (size_t i = 0; i < radii_.size(); ++i) {
                const double w = bin_weight_ == BinWeight::kVolume
                                     ? weights_[i] / sphere_volume(radii_[i])
                                     : weights_[i];
                nodes.push_back({radii_[i], w, w});
            }
        }
        normalise();
        return nodes;
    }

    // Composite trapezoid on a uniform r grid with Δx = k Δr ≤ max_dx and an even number of
    // intervals, so that every other node forms the nested rule of step 2Δr.
    const double span = r_max_ - r_min_;
    const double want = std::ceil(span * k_per_um / options.max_dx);
    double intervals = std::max<double>(want, options.min_nodes - 1);
    if (std::fmod(intervals, 2.0) != 0.0) {
        intervals += 1.0;
    }
    if (!(intervals + 1.0 <= static_cast<double>(options.max_nodes))) {
        return bad(to_string() + ": needs " + num(intervals + 1.0) +
                   " radius nodes at max_dx = " + num(options.max_dx) +
                   " (limit max_nodes = " + std::to_string(options.max_nodes) + ")");
    }
    const int n_int = static_cast<int>(intervals);
    const double h = span / n_int;
    nodes.reserve(static_cast<size_t>(n_int) + 1);
    for (int j = 0; j <= n_int; ++j) {
        const double r = j == n_int ? r_max_ : r_min_ + h * j;
        const double end = (j == 0 || j == n_int) ? 0.5 : 1.0;
        const double p = pdf(r);
        const double fine = end * h * p;
        const double coarse = (j % 2 == 0) ? end * 2.0 * h * p : 0.0;
        nodes.push_back({r, fine, coarse});
    }
    normalise();
    return nodes;
}

std::string SizeDistribution::to_string() const {
    std::ostringstream os;
    os.precision(6);
    switch (kind_) {
        case Kind::kMonodisperse:
            os << "monodisperse(r=" << r_min_ << " µm)";
            break;
        case Kind::kLogNormal:
            os << "log-normal(α=" << alpha_ << ", β=" << beta_ << ", r∈[" << r_min_ << ", "
               << r_max_ << "] µm)";
            break;
        case Kind::kPowerLaw:
            os << "power-law(p=" << exponent_ << ", r∈[" << r_min_ << ", " << r_max_ << "] µm)";
            break;
        case Kind::kTabulated:
            os << "tabulated(" << radii_.size() << " radii in [" << r_min_ << ", " << r_max_
               << "] µm)";
            break;
        case Kind::kDiscrete:
            os << "discrete(" << radii_.size() << " bins in [" << r_min_ << ", " << r_max_
               << "] µm, " << (bin_weight_ == BinWeight::kVolume ? "volume" : "number")
               << " weights)";
            break;
    }
    return os.str();
}

}  // namespace hdr::mie
