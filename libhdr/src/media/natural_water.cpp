// SPDX-License-Identifier: MIT
#include "hdr/media/natural_water.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "hdr/core/format.h"
#include "hdr/media/materials.h"

#include "spectra_impl.h"

namespace hdr::media {
namespace {

// Spectral tables for the water model are sampled every 2.5 nm (the algae spectrum has
// 2 nm structure; the other inputs are smooth).
constexpr double kTableStepNm = 2.5;

Error invalid(const std::string& msg) {
    return make_error(ErrorCode::kInvalidArgument, "water", msg);
}

std::string num(double v) {
    return format_number(v);
}

Result<void> check_range(const char* what, double v, double lo, double hi, const char* unit) {
    if (!std::isfinite(v) || v < lo || v > hi) {
        return invalid(std::string(what) + " " + num(v) + unit + " outside [" + num(lo) + ", " +
                       num(hi) + "]" + unit);
    }
    return {};
}

Result<void> check_fraction(const char* what, double v) {
    if (!std::isfinite(v) || v < 0.0 || v >= 1.0) {
        return invalid(std::string(what) + " volume fraction " + num(v) +
                       " outside [0, 1) (allowed: 0 <= fraction < 1)");
    }
    return {};
}

}  // namespace

Result<void> PowerLawSizes::validate(const std::string& what) const {
    if (!std::isfinite(r_min_um) || !std::isfinite(r_max_um) || r_min_um <= 0.0 ||
        r_max_um <= r_min_um) {
        return make_error(ErrorCode::kInvalidArgument,
                          what,
                          "radius range [" + num(r_min_um) + ", " + num(r_max_um) +
                              "] um must satisfy 0 < r_min < r_max");
    }
    if (!std::isfinite(exponent)) {
        return make_error(ErrorCode::kInvalidArgument, what, "power-law exponent must be finite");
    }
    return {};
}

Result<void> WaterParams::validate() const {
    HDR_RETURN_IF_ERROR(check_range("salinity", salinity_ppt, 0.0, 40.0, " ppt"));
    HDR_RETURN_IF_ERROR(check_range("temperature", temperature_c, 0.0, 30.0, " C"));
    HDR_RETURN_IF_ERROR(check_fraction("mineral", mineral_volume_fraction));
    HDR_RETURN_IF_ERROR(check_fraction("algae", algae_volume_fraction));
    if (mineral_volume_fraction + algae_volume_fraction >= 1.0) {
        return invalid("mineral + algae volume fraction " +
                       num(mineral_volume_fraction + algae_volume_fraction) + " must be < 1");
    }
    HDR_RETURN_IF_ERROR(mineral_sizes.validate("water: mineral sizes"));
    HDR_RETURN_IF_ERROR(algae_sizes.validate("water: algae sizes"));
    if (!std::isfinite(mineral_relative_index) || mineral_relative_index <= 0.0 ||
        !std::isfinite(algae_relative_index) || algae_relative_index <= 0.0) {
        return invalid("relative indices must be > 0");
    }
    if (!std::isfinite(mineral_imag_index) || mineral_imag_index < 0.0) {
        return invalid("mineral imaginary index " + num(mineral_imag_index) + " must be >= 0");
    }
    if (bins_per_decade < 4) {
        return invalid("bins per decade " + std::to_string(bins_per_decade) + " must be >= 4");
    }
    if (!std::isfinite(algae_chlorophyll_kg_m3) || algae_chlorophyll_kg_m3 < 0.0) {
        return invalid("algae chlorophyll " + num(algae_chlorophyll_kg_m3) +
                       " kg/m^3 must be >= 0");
    }
    return {};
}

Result<OpticalProperties> compute_water(const WaterParams& params,
                                        const MediumOptions& options,
                                        const ProgressFn& progress) {
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(options.validate());
    const double s = params.salinity_ppt;
    const double t = params.temperature_c;
    HDR_ASSIGN_OR_RETURN(const mie::ComplexSpectrum host,
                         detail::tabulate_index("water: host", kTableStepNm, [&](double wl) {
                             return seawater_index(wl, s, t);
                         }));

    // Steep power laws (r^-4) change by orders of magnitude within one step of a uniform
    // radius grid near r_min; log-spaced bins with the exact number per bin do not.
    const double bins = params.bins_per_decade / options.size_step_scale;
    std::vector<mie::ParticleType> particles;
    if (params.mineral_volume_fraction > 0.0) {
        auto mineral_index = [&](double wl) {
            return Result<Complex>(
                Complex(params.mineral_relative_index * seawater_real_index(wl, s, t),
                        params.mineral_imag_index));
        };
        HDR_ASSIGN_OR_RETURN(
            mie::ComplexSpectrum index,
            detail::tabulate_index("water: minerals", kTableStepNm, mineral_index));
        auto sizes = detail::power_law_log_bins(params.mineral_sizes, bins);
        if (!sizes.ok()) {
            return sizes.error().with_context("water: mineral sizes");
        }
        mie::ParticleType p;
        p.name = "minerals";
        p.n_particle = std::move(index);
        p.size = std::move(*sizes);
        p.concentration = mie::Concentration::volume_fraction(params.mineral_volume_fraction);
        particles.push_back(std::move(p));
    }
    if (params.algae_volume_fraction > 0.0) {
        auto algae_index = [&](double wl) -> Result<Complex> {
            HDR_ASSIGN_OR_RETURN(const double k,
                                 algae_imaginary_index(wl, params.algae_chlorophyll_kg_m3));
            return Complex(params.algae_relative_index * seawater_real_index(wl, s, t), k);
        };
        HDR_ASSIGN_OR_RETURN(mie::ComplexSpectrum index,
                             detail::tabulate_index("water: algae", kTableStepNm, algae_index));
        auto sizes = detail::power_law_log_bins(params.algae_sizes, bins);
        if (!sizes.ok()) {
            return sizes.error().with_context("water: algae sizes");
        }
        mie::ParticleType p;
        p.name = "algae";
        p.n_particle = std::move(index);
        p.size = std::move(*sizes);
        p.concentration = mie::Concentration::volume_fraction(params.algae_volume_fraction);
        particles.push_back(std::move(p));
    }
    return compute_medium("water", host, particles, options, progress);
}

}  // namespace hdr::media
