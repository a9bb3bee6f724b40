// SPDX-License-Identifier: MIT
#include "hdr/media/materials.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <span>
#include <sstream>

namespace hdr::media {
namespace {

struct IndexRow {
    double wavelength_nm;
    double n;
    double k;
};

struct ValueRow {
    double wavelength_nm;
    double value;
};

struct PhytoRow {
    double wavelength_nm;
    double a_ph;
    double e_ph;
};

constexpr IndexRow kWater[] = {
#include "tables/water_index.inc"
};

constexpr IndexRow kMilkFat[] = {
#include "tables/milk_fat_index.inc"
};

constexpr IndexRow kIce[] = {
#include "tables/ice_warren_brandt_2008.inc"
};

constexpr ValueRow kRiboflavin[] = {
#include "tables/riboflavin_absorbance.inc"
};

constexpr PhytoRow kPhyto[] = {
#include "tables/phytoplankton_bricaud_1998.inc"
};

Error out_of_range(const char* what, double wl, double lo, double hi) {
    std::ostringstream os;
    os << what << ": wavelength " << wl << " nm outside the tabulated range [" << lo << ", " << hi
       << "] nm";
    return make_error(ErrorCode::kInvalidArgument, "", os.str());
}

// Index of the table segment [i, i+1] containing wl (tables are short; a binary search over
// the wavelength column). Precondition: wl inside the table.
template <typename Row>
size_t segment(std::span<const Row> rows, double wl) {
    auto it = std::upper_bound(
        rows.begin(), rows.end(), wl, [](double w, const Row& r) { return w < r.wavelength_nm; });
    size_t hi = static_cast<size_t>(it - rows.begin());
    hi = std::clamp<size_t>(hi, 1, rows.size() - 1);
    return hi - 1;
}

template <typename Row>
bool inside(std::span<const Row> rows, double wl) {
    // Tolerance for grids computed by repeated addition (375 + 16 * 25 = 775.0000000001).
    constexpr double kTol = 1e-9;
    return wl >= rows.front().wavelength_nm - kTol && wl <= rows.back().wavelength_nm + kTol;
}

template <typename Row, typename F>
double lerp_column(std::span<const Row> rows, double wl, F column) {
    wl = std::clamp(wl, rows.front().wavelength_nm, rows.back().wavelength_nm);
    size_t i = segment(rows, wl);
    const Row& a = rows[i];
    const Row& b = rows[i + 1];
    double t = (wl - a.wavelength_nm) / (b.wavelength_nm - a.wavelength_nm);
    return column(a) + t * (column(b) - column(a));
}

Result<Complex> index_from(std::span<const IndexRow> rows, const char* what, double wl) {
    if (!std::isfinite(wl) || !inside(rows, wl)) {
        return out_of_range(what, wl, rows.front().wavelength_nm, rows.back().wavelength_nm);
    }
    return Complex(lerp_column(rows, wl, [](const IndexRow& r) { return r.n; }),
                   lerp_column(rows, wl, [](const IndexRow& r) { return r.k; }));
}

bool in_model_range(double wl) {
    return std::isfinite(wl) && wl >= kMinWavelengthNm - 1e-9 && wl <= kMaxWavelengthNm + 1e-9;
}

}  // namespace

Result<Complex> water_index(double wavelength_nm) {
    return index_from(kWater, "water index (Hale & Querry 1973, Pope & Fry 1997)", wavelength_nm);
}

double seawater_real_index(double wavelength_nm, double salinity_ppt, double temperature_c) {
    // Quan & Fry 1995, Appl. Opt. 34:3477 (coefficients n0..n9 of their empirical equation).
    constexpr double n0 = 1.31405, n1 = 1.779e-4, n2 = -1.05e-6, n3 = 1.6e-8, n4 = -2.02e-6;
    constexpr double n5 = 15.868, n6 = 0.01155, n7 = -0.00423, n8 = -4382.0, n9 = 1.1455e6;
    const double s = salinity_ppt;
    const double t = temperature_c;
    const double l = wavelength_nm;
    return n0 + (n1 + n2 * t + n3 * t * t) * s + n4 * t * t + (n5 + n6 * s + n7 * t) / l +
           n8 / (l * l) + n9 / (l * l * l);
}

Result<Complex> seawater_index(double wavelength_nm, double salinity_ppt, double temperature_c) {
    HDR_ASSIGN_OR_RETURN(const Complex w, water_index(wavelength_nm));
    return Complex(seawater_real_index(wavelength_nm, salinity_ppt, temperature_c), w.imag());
}

Result<Complex> ice_index(double wavelength_nm) {
    return index_from(kIce, "ice index (Warren & Brandt 2008)", wavelength_nm);
}

Result<Complex> milk_fat_index(double wavelength_nm) {
    return index_from(kMilkFat, "milk fat index (Michalski et al. 2001)", wavelength_nm);
}

Result<double> riboflavin_molar_absorption(double wavelength_nm) {
    std::span<const ValueRow> rows(kRiboflavin);
    if (!std::isfinite(wavelength_nm) || !inside(rows, wavelength_nm)) {
        return out_of_range("riboflavin absorbance (Du et al. 1998)",
                            wavelength_nm,
                            rows.front().wavelength_nm,
                            rows.back().wavelength_nm);
    }
    // 33 000 M^-1 cm^-1 = 3.3e6 M^-1 m^-1 at 266.5 nm, where the absorbance is 0.25654.
    constexpr double kScale = 3.3e6 / 0.25654;
    return kScale * lerp_column(rows, wavelength_nm, [](const ValueRow& r) { return r.value; });
}

Result<double> phytoplankton_specific_absorption(double wavelength_nm) {
    if (!in_model_range(wavelength_nm)) {
        return out_of_range(
            "phytoplankton absorption (Bricaud et al. 1998, held outside "
            "400-700 nm)",
            wavelength_nm,
            kMinWavelengthNm,
            kMaxWavelengthNm);
    }
    // lerp_column clamps to the table, i.e. holds the 400 and 700 nm values outside.
    return lerp_column(
        std::span<const PhytoRow>(kPhyto), wavelength_nm, [](const PhytoRow& r) { return r.a_ph; });
}

Result<double> algae_imaginary_index(double wavelength_nm, double intracellular_chl_kg_m3) {
    HDR_ASSIGN_OR_RETURN(const double a, phytoplankton_specific_absorption(wavelength_nm));
    // a*_ph [m^2/mg] * c_i [mg/m^3] = absorption coefficient of the cell material [1/m].
    const double absorption_per_m = a * intracellular_chl_kg_m3 * 1e6;
    return absorption_per_m * wavelength_nm * 1e-9 / (4.0 * std::numbers::pi);
}

double pure_ice_density(double temperature_c) {
    return 0.917 - 1.403e-4 * temperature_c;
}

double brine_salinity(double temperature_c) {
    const double t = temperature_c;
    return 1.725 - 18.756 * t - 0.3964 * t * t;
}

double brine_density(double salinity_ppt) {
    return 1.0 + 0.0008 * salinity_ppt;
}

}  // namespace hdr::media
