// SPDX-License-Identifier: MIT
#include "hdr/media/milk.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "hdr/core/format.h"
#include "hdr/media/materials.h"

namespace hdr::media {
namespace {

// Frisvad's default fat sizes (plain milk()), media-models.md.
constexpr double kDefaultFatRvsUm = 0.475;
constexpr double kDefaultFatCsUm = 0.285;
constexpr double kFatCoefficientOfVariation = 0.6;
constexpr double kFatRMinUm = 0.005;
constexpr double kFatRMaxUm = 10.0;
constexpr double kCaseinRMaxNm = 150.0;  // bound of the transformed variable t = r/(150 - r)
constexpr double kCaseinBinNm = 1.0;

Error invalid(const std::string& msg) {
    return make_error(ErrorCode::kInvalidArgument, "milk", msg);
}

std::string num(double v) {
    return format_number(v);
}

double fat_volume_fraction(double w_fat) {
    return (w_fat / kMilkFatDensity) / (100.0 / kMilkDensity);
}

double casein_volume_fraction(double w_protein) {
    return kCaseinShareOfProtein * (w_protein / kCaseinDensity) / (100.0 / kMilkDensity);
}

// Table wavelengths of the host (the water and riboflavin tables share them).
std::vector<double> table_wavelengths_nm() {
    std::vector<double> wl;
    for (int i = 0; i < 17; ++i) {
        wl.push_back(375.0 + 25.0 * i);
    }
    return wl;
}

}  // namespace

Result<void> MilkParams::validate() const {
    if (!std::isfinite(fat_weight_percent) || fat_weight_percent < 0.0) {
        return invalid("fat content " + num(fat_weight_percent) +
                       " weight-% must be >= 0 (allowed: fat >= 0, protein >= 0, fat + protein "
                       "<= 100)");
    }
    if (!std::isfinite(protein_weight_percent) || protein_weight_percent < 0.0) {
        return invalid("protein content " + num(protein_weight_percent) +
                       " weight-% must be >= 0 (allowed: fat >= 0, protein >= 0, fat + "
                       "protein <= 100)");
    }
    if (fat_weight_percent + protein_weight_percent > 100.0) {
        return invalid("fat + protein = " + num(fat_weight_percent + protein_weight_percent) +
                       " weight-% exceeds 100");
    }
    const double vf =
        fat_volume_fraction(fat_weight_percent) + casein_volume_fraction(protein_weight_percent);
    if (vf >= 1.0) {
        return invalid("fat " + num(fat_weight_percent) + " % and protein " +
                       num(protein_weight_percent) + " % give particle volume fraction " + num(vf) +
                       " >= 1 (densities: fat 0.915, casein 1.11, milk 1.030 g/mL)");
    }
    if (homogenization_mpa) {
        const double p = *homogenization_mpa;
        if (!std::isfinite(p) || p < 0.0 || p > kMaxHomogenizationMpa) {
            return invalid("homogenization pressure " + num(p) + " MPa outside [0, 50] MPa " +
                           "(0 = unhomogenized; the range of the size model)");
        }
    }
    if (!std::isfinite(riboflavin_mg_per_100g) || riboflavin_mg_per_100g < 0.0) {
        return invalid("riboflavin " + num(riboflavin_mg_per_100g) + " mg/100 g must be >= 0");
    }
    if (!std::isfinite(casein_r_vs_nm) || casein_r_vs_nm <= 0.0 ||
        casein_r_vs_nm >= kCaseinRMaxNm) {
        return invalid("casein r_vs " + num(casein_r_vs_nm) + " nm outside (0, 150) nm");
    }
    if (!std::isfinite(casein_c_s) || casein_c_s <= 0.0) {
        return invalid("casein c_s " + num(casein_c_s) + " must be > 0");
    }
    return {};
}

std::string MilkComposition::to_string() const {
    std::ostringstream os;
    os << "milk: fat vf " << fat_volume_fraction << " (r_vs " << fat_r_vs_um << " um, c_s "
       << fat_c_s_um << " um), casein vf " << casein_volume_fraction << ", riboflavin "
       << riboflavin_molar << " mol/L";
    return os.str();
}

Result<MilkComposition> milk_composition(const MilkParams& params) {
    HDR_RETURN_IF_ERROR(params.validate());
    MilkComposition c;
    c.fat_volume_fraction = fat_volume_fraction(params.fat_weight_percent);
    c.casein_volume_fraction = casein_volume_fraction(params.protein_weight_percent);
    // mol per litre of milk: (g per 100 g) / (g/mol) per (100 g / density in g/mL) mL.
    c.riboflavin_molar = (params.riboflavin_mg_per_100g * 1e-3 / kRiboflavinMolarMass) /
                         (100.0 / kMilkDensity * 1e-3);
    if (!params.homogenization_mpa) {
        c.fat_r_vs_um = kDefaultFatRvsUm;
        c.fat_c_s_um = kDefaultFatCsUm;
        return c;
    }
    // Frisvad's homogenisation model (media-models.md): radii in um, v = fat weight-%.
    const double v = params.fat_weight_percent;
    const double p = *params.homogenization_mpa;
    const double cv2 = kFatCoefficientOfVariation * kFatCoefficientOfVariation;
    if (v <= 0.0) {
        c.fat_r_vs_um = kDefaultFatRvsUm;  // no fat: the size is irrelevant
        c.fat_c_s_um = kDefaultFatCsUm;
        return c;
    }
    const double r_p50 = 7.481403922e-4 * v * v + 3.203991829e-2 * v + 0.1162155667;
    const double r_p0 =
        v < 2.0 ? -0.2528033794 * v * v + 1.418606759 * v : 1.456189142 * std::pow(v, 0.36);
    const double beta = std::log10(r_p0);
    const double alpha = (beta - std::log10(r_p50)) / std::log10(50.0);
    const double r = p > 0.0 ? std::pow(10.0, beta - alpha * std::log10(p)) : r_p0;
    c.fat_r_vs_um = r / (1.0 + cv2);
    c.fat_c_s_um = kFatCoefficientOfVariation * c.fat_r_vs_um;
    return c;
}

Result<mie::ComplexSpectrum> milk_host(const MilkParams& params) {
    HDR_ASSIGN_OR_RETURN(const MilkComposition comp, milk_composition(params));
    std::vector<double> wl_um;
    std::vector<Complex> n;
    for (double wl : table_wavelengths_nm()) {
        auto w = water_index(wl);
        auto eps = riboflavin_molar_absorption(wl);  // M^-1 m^-1
        if (!w.ok() || !eps.ok()) {
            return make_error(ErrorCode::kInternal, "milk", "host table lookup failed");
        }
        // Natural absorption coefficient ln(10) c eps [1/m] -> n' = a lambda / (4 pi).
        const double a_per_m = std::numbers::ln10 * comp.riboflavin_molar * *eps;
        const double k = w->imag() + a_per_m * wl * 1e-9 / (4.0 * std::numbers::pi);
        wl_um.push_back(wl * 1e-3);
        n.emplace_back(w->real(), k);
    }
    return mie::ComplexSpectrum::table(std::move(wl_um), std::move(n));
}

namespace {

// The fat globules: the fat's index tabulated over the medium's wavelengths, and Frisvad's
// log-normal size distribution.
Result<mie::ParticleType> fat_globules(const MilkComposition& comp) {
    std::vector<double> wl_um;
    std::vector<Complex> n;
    for (double wl : table_wavelengths_nm()) {
        HDR_ASSIGN_OR_RETURN(const Complex f, milk_fat_index(wl));
        wl_um.push_back(wl * 1e-3);
        n.push_back(f);
    }
    auto fat_index = mie::ComplexSpectrum::table(std::move(wl_um), std::move(n));
    if (!fat_index.ok()) {
        return fat_index.error().with_context("milk");
    }
    // Frisvad's fat distribution is the log-normal of (r_vs, c_s) used as VOLUME weights
    // (N_i ∝ pdf(r_i)/r_i³, media-models.md). Dividing a log-normal pdf in r by r³ gives
    // again a log-normal, with α shifted by −3β², so the number distribution handed to
    // the quadrature is log_normal(α − 3β², β): exact, with no binning.
    const double beta2 =
        std::log(comp.fat_c_s_um * comp.fat_c_s_um / (comp.fat_r_vs_um * comp.fat_r_vs_um) + 1.0);
    const double alpha = std::log(comp.fat_r_vs_um) - 0.5 * beta2;
    auto sizes = mie::SizeDistribution::log_normal(
        alpha - 3.0 * beta2, std::sqrt(beta2), kFatRMinUm, kFatRMaxUm);
    if (!sizes.ok()) {
        return sizes.error().with_context("milk: fat globule sizes");
    }
    mie::ParticleType fat;
    fat.name = "fat";
    fat.n_particle = std::move(*fat_index);
    fat.size = std::move(*sizes);
    fat.concentration = mie::Concentration::volume_fraction(comp.fat_volume_fraction);
    return fat;
}

// The casein micelles: Frisvad's bounded log-normal in bins of kCaseinBinNm (scaled by
// size_step_scale).
Result<mie::ParticleType> casein_micelles(const MilkParams& params,
                                          const MilkComposition& comp,
                                          const MediumOptions& options) {
    // Frisvad's bounded log-normal: pdf of ln t ~ N(alpha, beta^2) in t = r/(150 nm - r),
    // with the (r_vs, c_s) parametrisation applied to t, evaluated at the r bin centres
    // without a Jacobian; the bins carry volume shares (BinWeight::kVolume).
    const double t_vs = params.casein_r_vs_nm / (kCaseinRMaxNm - params.casein_r_vs_nm);
    const double beta2 = std::log(params.casein_c_s * params.casein_c_s / (t_vs * t_vs) + 1.0);
    const double alpha = std::log(t_vs) - 0.5 * beta2;
    const double beta = std::sqrt(beta2);
    const double dr = kCaseinBinNm * options.size_step_scale;
    std::vector<double> radii_um;
    std::vector<double> weights;
    for (double r = 0.5 * dr; r < kCaseinRMaxNm; r += dr) {
        const double t = r / (kCaseinRMaxNm - r);
        const double z = (std::log(t) - alpha) / beta;
        const double w = std::exp(-0.5 * z * z) / (t * beta * std::sqrt(2.0 * std::numbers::pi));
        if (w > 0.0 && std::isfinite(w)) {
            radii_um.push_back(r * 1e-3);
            weights.push_back(w);
        }
    }
    auto sizes = mie::SizeDistribution::discrete(
        std::move(radii_um), std::move(weights), mie::BinWeight::kVolume);
    if (!sizes.ok()) {
        return sizes.error().with_context("milk: casein micelle sizes");
    }
    mie::ParticleType casein;
    casein.name = "casein";
    casein.n_particle = mie::ComplexSpectrum::constant({kCaseinIndex, 0.0});
    casein.size = std::move(*sizes);
    casein.concentration = mie::Concentration::volume_fraction(comp.casein_volume_fraction);
    return casein;
}

}  // namespace

Result<OpticalProperties> compute_milk(const MilkParams& params,
                                       const MediumOptions& options,
                                       const ProgressFn& progress) {
    HDR_ASSIGN_OR_RETURN(const MilkComposition comp, milk_composition(params));
    HDR_RETURN_IF_ERROR(options.validate());
    HDR_ASSIGN_OR_RETURN(const mie::ComplexSpectrum host, milk_host(params));
    std::vector<mie::ParticleType> particles;
    if (comp.fat_volume_fraction > 0.0) {
        HDR_ASSIGN_OR_RETURN(mie::ParticleType fat, fat_globules(comp));
        particles.push_back(std::move(fat));
    }
    if (comp.casein_volume_fraction > 0.0) {
        HDR_ASSIGN_OR_RETURN(mie::ParticleType casein, casein_micelles(params, comp, options));
        particles.push_back(std::move(casein));
    }
    return compute_medium("milk", host, particles, options, progress);
}

}  // namespace hdr::media
