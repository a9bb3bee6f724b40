// SPDX-License-Identifier: MIT
#include "hdr/media/ice.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "hdr/core/format.h"
#include "hdr/media/materials.h"

#include "spectra_impl.h"

namespace hdr::media {
namespace {

constexpr double kTableStepNm = 5.0;

Error invalid(const std::string& msg) {
    return make_error(ErrorCode::kInvalidArgument, "ice", msg);
}

std::string num(double v) {
    return format_number(v);
}

struct Cubic {
    double c0, c1, c2, c3;

    double operator()(double t) const { return c0 + t * (c1 + t * (c2 + t * c3)); }
};

// Cox & Weeks 1983, J. Glaciol. 29(102), coefficients of F1(T) and F2(T) for
// -22.9 <= T <= -2 and -30 <= T < -22.9; Lepparanta & Manninen 1988 for -2 < T <= 0.
struct CoxWeeksBranch {
    Cubic f1;
    Cubic f2;
};

CoxWeeksBranch cox_weeks_branch(double t) {
    if (t > -2.0) {
        return {{-4.1221e-2, -18.407, 5.8402e-1, 2.1454e-1},
                {9.0312e-2, -1.6111e-2, 1.2291e-4, 1.3603e-4}};
    }
    if (t >= -22.9) {
        return {{-4.732, -22.45, -6.397e-1, -1.074e-2},
                {8.903e-2, -1.763e-2, -5.330e-4, -8.801e-6}};
    }
    return {{9899.0, 1309.0, 55.27, 0.7160}, {8.547, 1.089, 4.518e-2, 5.819e-4}};
}

}  // namespace

Result<void> IceParams::validate() const {
    if (!std::isfinite(temperature_c) || temperature_c < kIceMinTemperatureC ||
        temperature_c > kIceMaxTemperatureC) {
        return invalid("temperature " + num(temperature_c) + " C outside [" +
                       num(kIceMinTemperatureC) + ", " + num(kIceMaxTemperatureC) +
                       "] C, where the Cox & Weeks (1983) / Lepparanta & Manninen (1988) brine "
                       "and gas equations hold");
    }
    if (!std::isfinite(salinity_ppt) || salinity_ppt < 0.0 || salinity_ppt > 40.0) {
        return invalid("salinity " + num(salinity_ppt) + " ppt outside [0, 40] ppt");
    }
    if (!std::isfinite(density_g_cm3) || density_g_cm3 <= 0.0) {
        return invalid("density " + num(density_g_cm3) + " g/cm^3 must be > 0");
    }
    HDR_RETURN_IF_ERROR(bubble_sizes.validate("ice: bubble sizes"));
    HDR_RETURN_IF_ERROR(brine_sizes.validate("ice: brine sizes"));
    if (bins_per_decade < 4) {
        return invalid("bins per decade " + std::to_string(bins_per_decade) + " must be >= 4");
    }
    return {};
}

std::string IceComposition::to_string() const {
    std::ostringstream os;
    os << "ice: brine vf " << brine_volume_fraction << " (S_b " << brine_salinity_ppt
       << " ppt), air vf " << air_volume_fraction << ", pure ice density " << pure_ice_density
       << " g/cm^3";
    return os.str();
}

Result<IceComposition> ice_composition(const IceParams& params) {
    HDR_RETURN_IF_ERROR(params.validate());
    const double t = params.temperature_c;
    const double s = params.salinity_ppt;
    const double rho = params.density_g_cm3;
    const CoxWeeksBranch b = cox_weeks_branch(t);
    const double f1 = b.f1(t);
    const double f2 = b.f2(t);
    IceComposition c;
    c.pure_ice_density = pure_ice_density(t);
    c.brine_salinity_ppt = s > 0.0 ? brine_salinity(t) : 0.0;
    c.brine_volume_fraction = rho * s / f1;
    c.air_volume_fraction = 1.0 - rho / c.pure_ice_density + rho * s * f2 / f1;
    if (c.air_volume_fraction < -1e-12) {
        // v_a = 0 at rho_max = 1 / (1/rho_i - S F2/F1).
        const double rho_max = 1.0 / (1.0 / c.pure_ice_density - s * f2 / f1);
        return invalid("density " + num(rho) + " g/cm^3 is above that of gas-free ice at " +
                       num(t) + " C and " + num(s) + " ppt (at most " + num(rho_max) +
                       " g/cm^3): negative air volume");
    }
    c.air_volume_fraction = std::max(0.0, c.air_volume_fraction);
    if (c.brine_volume_fraction + c.air_volume_fraction >= 1.0) {
        return invalid("brine (" + num(c.brine_volume_fraction) + ") + air (" +
                       num(c.air_volume_fraction) + ") volume fractions reach 1 at " + num(t) +
                       " C, " + num(s) + " ppt, " + num(rho) + " g/cm^3");
    }
    return c;
}

double equivalent_sphere_radius_cylinder(double radius_um, double length_um) {
    return 3.0 * radius_um * length_um / (2.0 * (length_um + radius_um));
}

Result<OpticalProperties> compute_ice(const IceParams& params,
                                      const MediumOptions& options,
                                      const ProgressFn& progress) {
    HDR_ASSIGN_OR_RETURN(const IceComposition comp, ice_composition(params));
    HDR_RETURN_IF_ERROR(options.validate());
    HDR_ASSIGN_OR_RETURN(const mie::ComplexSpectrum host,
                         detail::tabulate_index("ice: host", kTableStepNm, ice_index));
    const double bins = params.bins_per_decade / options.size_step_scale;
    std::vector<mie::ParticleType> particles;
    if (comp.air_volume_fraction > 0.0) {
        auto sizes = detail::power_law_log_bins(params.bubble_sizes, bins);
        if (!sizes.ok()) {
            return sizes.error().with_context("ice: bubble sizes");
        }
        mie::ParticleType p;
        p.name = "bubbles";
        p.n_particle = mie::ComplexSpectrum::constant({1.0, 0.0});
        p.size = std::move(*sizes);
        p.concentration = mie::Concentration::volume_fraction(comp.air_volume_fraction);
        particles.push_back(std::move(p));
    }
    if (comp.brine_volume_fraction > 0.0) {
        const double s_b = comp.brine_salinity_ppt;
        // Brine at its freezing point: Quan & Fry at S_b and 0 C (the coldest temperature of
        // their fit), imaginary part of pure water.
        auto brine_index = [&](double wl) -> Result<Complex> {
            HDR_ASSIGN_OR_RETURN(const Complex w, water_index(wl));
            return Complex(seawater_real_index(wl, s_b, 0.0), w.imag());
        };
        HDR_ASSIGN_OR_RETURN(mie::ComplexSpectrum index,
                             detail::tabulate_index("ice: brine", kTableStepNm, brine_index));
        auto sizes = detail::power_law_log_bins(params.brine_sizes, bins);
        if (!sizes.ok()) {
            return sizes.error().with_context("ice: brine sizes");
        }
        mie::ParticleType p;
        p.name = "brine";
        p.n_particle = std::move(index);
        p.size = std::move(*sizes);
        p.concentration = mie::Concentration::volume_fraction(comp.brine_volume_fraction);
        particles.push_back(std::move(p));
    }
    return compute_medium("ice", host, particles, options, progress);
}

}  // namespace hdr::media
