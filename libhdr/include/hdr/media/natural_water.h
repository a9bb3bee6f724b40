// SPDX-License-Identifier: MIT
#pragma once

/// Natural (ocean, coastal, lake) water as a participating medium: a saline host with
/// mineral particles and algae (phytoplankton) given as volume fractions, after the ocean
/// water model of Frisvad, Christensen & Jensen 2007 (ACM TOG 26(3) 60).
///
/// Use this for: σ_s, σ_a, g, phase tables of clear to turbid waters at 375–775 nm. Not for:
/// dissolved organic matter (CDOM; not modelled), bubbles, or waters outside 0–40 ‰ and
/// 0–30 °C.
///
/// Model:
/// * Host: seawater_index (materials.h): real part Quan & Fry 1995 (salinity, temperature),
///   imaginary part pure water (Pope & Fry 1997, Hale & Querry 1973).
/// * Minerals: relative index m = 1.15 (real part n = 1.15 Re n_host(λ)); 1.15 is the
///   inorganic component of the bimodal index distribution of Zaneveld, Roach & Pak 1974,
///   "The determination of the index of refraction distribution of oceanic particulates",
///   J. Geophys. Res. 79(27), 1974. Absorption: n' = mineral_imag_index (default 0: no
///   measured spectrum is in this repository, so minerals are treated as non-absorbing
///   unless you give one).
/// * Algae: relative index 1.05 (the organic component of Zaneveld et al. 1974), absorbing
///   through chlorophyll: n' = a*_ph(λ) c_i λ/(4π) (materials.h algae_imaginary_index) with
///   a*_ph of Bricaud et al. 1998 (peaks at 440 and 674 nm) and c_i the intracellular
///   chlorophyll a concentration (default 3 kg m⁻³: our choice, of the order of the values
///   considered by Morel & Bricaud 1981, Deep-Sea Res. 28A:1375; not a measured table).
/// * Sizes: power laws n(r) ∝ r^(−exponent) (a Junge distribution; slopes near 4 are typical
///   of marine particles, Bader 1970, J. Geophys. Res. 75:2822). The radius ranges below
///   are our defaults, not measured values: minerals 0.05–5 µm, algae 0.5–10 µm. They are
///   integrated on log-spaced bins (exact number per bin, mie::SizeDistribution::discrete):
///   a uniform radius grid resolves r^−4 poorly near r_min.

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/media/optical_properties.h"

namespace hdr::media {

/// A power-law size distribution n(r) ∝ r^(−exponent) on [r_min, r_max], radii in µm.
struct PowerLawSizes {
    double r_min_um = 0.1;
    double r_max_um = 10.0;
    double exponent = 4.0;
    Result<void> validate(const std::string& what) const;
};

struct WaterParams {
    double salinity_ppt = 35.0;            ///< ‰, [0, 40]
    double temperature_c = 20.0;           ///< °C, [0, 30] (range of Quan & Fry 1995)
    double mineral_volume_fraction = 0.0;  ///< [0, 1), with algae < 1
    double algae_volume_fraction = 0.0;    ///< [0, 1)
    PowerLawSizes mineral_sizes{0.05, 5.0, 4.0};
    PowerLawSizes algae_sizes{0.5, 10.0, 4.0};
    double mineral_relative_index = 1.15;  ///< Re(n)/Re(n_host), > 0
    double mineral_imag_index = 0.0;       ///< n' of mineral material, ≥ 0
    double algae_relative_index = 1.05;    ///< Re(n)/Re(n_host), > 0
    double algae_chlorophyll_kg_m3 = 3.0;  ///< intracellular chlorophyll a, ≥ 0
    int bins_per_decade = 64;              ///< log-spaced radius bins of the power laws, ≥ 4

    /// Errors (kInvalidArgument) naming the parameter and the allowed range.
    Result<void> validate() const;
};

/// The optical properties of the water on options' grid. Particle type names: "minerals",
/// "algae" (types with zero volume fraction are left out).
Result<OpticalProperties> compute_water(const WaterParams& params,
                                        const MediumOptions& options = {},
                                        const ProgressFn& progress = {});

}  // namespace hdr::media
