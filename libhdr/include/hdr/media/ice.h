// SPDX-License-Identifier: MIT
#pragma once

/// Ice (sea ice, icebergs, "white ice", compacted snow) as a participating medium: a pure-ice
/// host with air bubbles and brine inclusions whose volume fractions follow from the
/// temperature, bulk salinity and bulk density (Cox & Weeks 1983), after the ice models of
/// Frisvad, Christensen & Jensen 2007 (ACM TOG 26(3) 60).
///
/// Use this for: σ_s, σ_a, g, phase tables of bubbly and briny ice at 375–775 nm. Not for:
/// ice with algae or sediment, or temperatures outside [−30, −0.5] °C.
///
/// Model:
/// * Host: pure ice, Warren & Brandt 2008 (materials.h ice_index).
/// * Volume fractions: Cox & Weeks 1983, "Equations for determining the gas and brine
///   volumes in sea-ice samples", J. Glaciol. 29(102):306–316:
///     v_b = ρ S / F1(T),   v_a = 1 − ρ/ρ_i + ρ S F2(T)/F1(T),
///   ρ bulk density (g cm⁻³), S bulk salinity (‰), ρ_i = 0.917 − 1.403e-4 T, F_k(T) =
///   a0 + a1 T + a2 T² + a3 T³ with Cox & Weeks' coefficients for −30 ≤ T < −2 °C (two
///   branches split at −22.9 °C) and those of Leppäranta & Manninen 1988 ("The brine and
///   gas content of sea ice with attention to low salinities and high temperatures", Finnish
///   Institute of Marine Research, internal report) for −2 ≤ T ≤ −0.5 °C (the polynomials diverge
///   as T → 0). Salinity 0 gives fresh (glacier/lake) ice: v_a = 1 − ρ/ρ_i.
/// * Brine: real index seawater_real_index at the brine salinity S_b(T) (materials.h
///   brine_salinity) and 0 °C — Quan & Fry extrapolated beyond their 35 ‰ (documented
///   approximation) — and the absorption of pure water. Air bubbles: n = 1.
/// * Shapes and sizes: inclusions are spheres of equal volume-to-surface ratio (r = 3V/A;
///   equivalent_sphere_radius_cylinder converts elongated brine tubes), with power-law
///   number distributions of those radii. The default ranges and exponents below are OUR
///   choices (no measured size table is in this repository): bubbles 10–500 µm, brine
///   10–250 µm, exponent 1.5 for both (volume dominated by the large inclusions).
/// * Large inclusions (size parameters up to ~10⁴) are integrated on log-spaced radius bins
///   (mie::SizeDistribution::discrete, number weights from the exact power-law integral per
///   bin); Mie efficiencies of such spheres vary smoothly with r once averaged over ripples.

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/media/natural_water.h"
#include "hdr/media/optical_properties.h"

namespace hdr::media {

inline constexpr double kIceMinTemperatureC = -30.0;  ///< coldest of Cox & Weeks' fits
inline constexpr double kIceMaxTemperatureC = -0.5;   ///< warmest accepted (see above)

struct IceParams {
    double temperature_c = -5.0;  ///< °C, [−30, −0.5]
    double salinity_ppt = 4.0;    ///< bulk salinity, ‰, ≥ 0
    double density_g_cm3 = 0.9;   ///< bulk density, g cm⁻³, (0, ρ of gas-free ice]
    PowerLawSizes bubble_sizes{10.0, 500.0, 1.5};
    PowerLawSizes brine_sizes{10.0, 250.0, 1.5};
    int bins_per_decade = 32;  ///< log-spaced radius bins for the inclusions, ≥ 4

    /// Errors (kInvalidArgument) naming the parameter and range; the volume fractions are
    /// checked by ice_composition (negative air volume: density too high for T and S).
    Result<void> validate() const;
};

/// Volume fractions from Cox & Weeks 1983.
struct IceComposition {
    double brine_volume_fraction = 0.0;
    double air_volume_fraction = 0.0;
    double pure_ice_density = 0.0;    ///< g cm⁻³
    double brine_salinity_ppt = 0.0;  ///< S_b(T)
    std::string to_string() const;
};

/// Cox & Weeks (with Leppäranta & Manninen above −2 °C). Errors: parameters invalid, or
/// v_a < 0 (the bulk density exceeds that of gas-free ice of this T and S; the message gives
/// the largest allowed density), or v_a + v_b ≥ 1.
Result<IceComposition> ice_composition(const IceParams& params);

/// Radius of the sphere with the same volume-to-surface ratio as a cylinder of radius a and
/// length L (µm): r = 3V/A = 3 a L / (2 (L + a)).
double equivalent_sphere_radius_cylinder(double radius_um, double length_um);

/// The optical properties of the ice on options' grid. Particle type names: "bubbles",
/// "brine" (types with zero volume fraction are left out).
Result<OpticalProperties> compute_ice(const IceParams& params,
                                      const MediumOptions& options = {},
                                      const ProgressFn& progress = {});

}  // namespace hdr::media
