// SPDX-License-Identifier: MIT
#pragma once

/// Milk as a participating medium from its fat and protein contents: the appearance model of
/// Frisvad, Christensen & Jensen, "Computing the scattering properties of participating media
/// using Lorenz-Mie theory", ACM TOG 26(3), article 60, 2007 (Frisvad below), §6, with the
/// inputs listed in references/media-models.md.
///
/// Use this for: σ_s, σ_a, g, phase tables of cow's milk (skim to cream) at 375–775 nm, from
/// weight-% fat and protein and the homogenisation pressure. Not for: soy milk, other
/// emulsions (build your own particle types with hdr::media::compute_medium).
///
/// Model:
/// * Host: water (materials.h water_index) with dissolved riboflavin: n'_host = n'_water +
///   ln(10) c ε(λ) λ/(4π), c = (m_B2/376.3682 g mol⁻¹)/(100 g/ρ_milk) with m_B2 in g per 100 g
///   (default 0.17 mg, Fox & McSweeney 1998) and ρ_milk = 1.030 g mL⁻¹.
/// * Fat globules: index milk_fat_index (Michalski et al. 2001); volume fraction
///   φ_fat = (w_fat/0.915)/(100/1.030); sizes on [0.005, 10] µm from the log-normal pdf
///   of (r_vs, c_s) (β² = ln(c_s²/r_vs² + 1), α = ln r_vs − β²/2) taken, as in Frisvad's
///   implementation, as the VOLUME distribution: number density ∝ pdf(r)/r³, which is the
///   log-normal (α − 3β², β) by number (mie::SizeDistribution::log_normal, integrated by the
///   mie quadrature instead of Frisvad's 0.05 µm bins), with r_vs from the homogenisation
///   model of Frisvad
///   (media-models.md): r_P50 = 7.481403922e-4 v² + 3.203991829e-2 v + 0.1162155667,
///   r_P0 = −0.2528033794 v² + 1.418606759 v (v < 2) or 1.456189142 v^0.36, β = log10 r_P0,
///   α = (β − log10 r_P50)/log10 50, r_vs = 10^(β − α log10 p)/(1 + 0.6²) for p > 0 MPa and
///   r_P0/(1 + 0.6²) for p = 0 (v = fat weight-%, radii µm), c_s = 0.6 r_vs. Without a
///   pressure, Frisvad's default sizes r_vs = 0.475 µm, c_s = 0.285 µm.
/// * Casein micelles: n = 1.503; φ_cas = 0.76 (w_protein/1.11)/(100/1.030) (76 % of milk
///   protein is casein); radii on 1 nm bins in (0, 150) nm with weights pdf(t(r_i)) of the
///   log-normal in t = r/(150 nm − r) given by r_vs = 43 nm (t = 0.4019) and c_s = 0.23 (in
///   t), the pdf evaluated on the r grid without a Jacobian and the bins scaled to the volume
///   fraction (Frisvad's discrete normalisation: mie::SizeDistribution::discrete with
///   BinWeight::kVolume).
/// * Bulk: mie::compute_bulk (host absorption included in σ_a).

#include <optional>
#include <string>

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/media/optical_properties.h"
#include "hdr/mie/bulk.h"
#include "hdr/mie/complex_spectrum.h"

namespace hdr::media {

inline constexpr double kMilkDensity = 1.030;     ///< g mL⁻¹ (Frisvad)
inline constexpr double kMilkFatDensity = 0.915;  ///< g mL⁻¹ (Frisvad)
inline constexpr double kCaseinDensity = 1.11;    ///< g mL⁻¹ (Frisvad)
inline constexpr double kCaseinShareOfProtein = 0.76;
inline constexpr double kRiboflavinMolarMass = 376.3682;  ///< g mol⁻¹ (C17H20N4O6)
inline constexpr double kMaxHomogenizationMpa = 50.0;     ///< range of the pressure model

struct MilkParams {
    double fat_weight_percent = 3.5;      ///< g fat per 100 g milk, ≥ 0
    double protein_weight_percent = 3.4;  ///< g protein per 100 g milk, ≥ 0
    /// Homogenisation pressure in MPa, [0, 50]; 0 = unhomogenised; unset = Frisvad's default
    /// fat sizes (r_vs = 0.475 µm, c_s = 0.285 µm).
    std::optional<double> homogenization_mpa;
    double riboflavin_mg_per_100g = 0.17;  ///< ≥ 0 (Fox & McSweeney 1998)
    double casein_r_vs_nm = 43.0;          ///< volume-to-surface mean radius, (0, 150) nm
    double casein_c_s = 0.23;              ///< standard deviation in t units, > 0

    /// Errors (kInvalidArgument) for negative contents, fat + protein > 100 %, particle
    /// volume fractions summing to ≥ 1, pressure outside [0, 50] MPa, and bad casein sizes.
    /// Messages name the parameter, the value and the allowed range.
    Result<void> validate() const;
};

/// Volume fractions and fat sizes implied by a MilkParams (no optics).
struct MilkComposition {
    double fat_volume_fraction = 0.0;
    double casein_volume_fraction = 0.0;
    double fat_r_vs_um = 0.0;       ///< volume-to-surface mean radius of the fat globules, µm
    double fat_c_s_um = 0.0;        ///< their standard deviation, µm
    double riboflavin_molar = 0.0;  ///< riboflavin concentration, mol L⁻¹
    std::string to_string() const;
};

/// The composition (validates the parameters first).
Result<MilkComposition> milk_composition(const MilkParams& params);

/// The host index spectrum (water + riboflavin) at the 25 nm table wavelengths 375–775 nm.
Result<mie::ComplexSpectrum> milk_host(const MilkParams& params);

/// The optical properties of the milk on options' wavelength grid. Particle type names:
/// "fat", "casein".
Result<OpticalProperties> compute_milk(const MilkParams& params,
                                       const MediumOptions& options = {},
                                       const ProgressFn& progress = {});

}  // namespace hdr::media
