// SPDX-License-Identifier: MIT
#include "hdr/core/cie.h"

#include <algorithm>
#include <cmath>

#include "hdr/core/error.h"

namespace hdr {
namespace {

// CIE 1931 2° standard colorimetric observer, 360-830 nm in 5 nm steps.
// Provenance: CIE 015:2004 "Colorimetry", Table T.4 (values as distributed by CVRL,
// cvrl.org, file ciexyz31.csv, sampled every 5 nm).
constexpr CieSample kCie1931[] = {
    {360, 0.0001299, 0.000003917, 0.0006061},
    {365, 0.0002321, 0.000006965, 0.001086},
    {370, 0.0004149, 0.00001239, 0.001946},
    {375, 0.0007416, 0.00002202, 0.003486},
    {380, 0.001368, 0.000039, 0.00645},
    {385, 0.002236, 0.000064, 0.01055},
    {390, 0.004243, 0.00012, 0.02005},
    {395, 0.00765, 0.000217, 0.03621},
    {400, 0.01431, 0.000396, 0.06785},
    {405, 0.02319, 0.00064, 0.1102},
    {410, 0.04351, 0.00121, 0.2074},
    {415, 0.07763, 0.00218, 0.3713},
    {420, 0.13438, 0.004, 0.6456},
    {425, 0.21477, 0.0073, 1.03905},
    {430, 0.2839, 0.0116, 1.3856},
    {435, 0.3285, 0.01684, 1.62296},
    {440, 0.34828, 0.023, 1.74706},
    {445, 0.34806, 0.0298, 1.7826},
    {450, 0.3362, 0.038, 1.77211},
    {455, 0.3187, 0.048, 1.7441},
    {460, 0.2908, 0.06, 1.6692},
    {465, 0.2511, 0.0739, 1.5281},
    {470, 0.19536, 0.09098, 1.28764},
    {475, 0.1421, 0.1126, 1.0419},
    {480, 0.09564, 0.13902, 0.81295},
    {485, 0.05795, 0.1693, 0.6162},
    {490, 0.03201, 0.20802, 0.46518},
    {495, 0.0147, 0.2586, 0.3533},
    {500, 0.0049, 0.323, 0.272},
    {505, 0.0024, 0.4073, 0.2123},
    {510, 0.0093, 0.503, 0.1582},
    {515, 0.0291, 0.6082, 0.1117},
    {520, 0.06327, 0.71, 0.07825},
    {525, 0.1096, 0.7932, 0.05725},
    {530, 0.1655, 0.862, 0.04216},
    {535, 0.22575, 0.91485, 0.02984},
    {540, 0.2904, 0.954, 0.0203},
    {545, 0.3597, 0.9803, 0.0134},
    {550, 0.43345, 0.99495, 0.00875},
    {555, 0.51205, 1.0, 0.00575},
    {560, 0.5945, 0.995, 0.0039},
    {565, 0.6784, 0.9786, 0.00275},
    {570, 0.7621, 0.952, 0.0021},
    {575, 0.8425, 0.9154, 0.0018},
    {580, 0.9163, 0.87, 0.00165},
    {585, 0.9786, 0.8163, 0.0014},
    {590, 1.0263, 0.757, 0.0011},
    {595, 1.0567, 0.6949, 0.001},
    {600, 1.0622, 0.631, 0.0008},
    {605, 1.0456, 0.5668, 0.0006},
    {610, 1.0026, 0.503, 0.00034},
    {615, 0.9384, 0.4412, 0.00024},
    {620, 0.85445, 0.381, 0.00019},
    {625, 0.7514, 0.321, 0.0001},
    {630, 0.6424, 0.265, 0.00005},
    {635, 0.5419, 0.217, 0.00003},
    {640, 0.4479, 0.175, 0.00002},
    {645, 0.3608, 0.1382, 0.00001},
    {650, 0.2835, 0.107, 0.0},
    {655, 0.2187, 0.0816, 0.0},
    {660, 0.1649, 0.061, 0.0},
    {665, 0.1212, 0.04458, 0.0},
    {670, 0.0874, 0.032, 0.0},
    {675, 0.0636, 0.0232, 0.0},
    {680, 0.04677, 0.017, 0.0},
    {685, 0.0329, 0.01192, 0.0},
    {690, 0.0227, 0.00821, 0.0},
    {695, 0.01584, 0.005723, 0.0},
    {700, 0.01135916, 0.004102, 0.0},
    {705, 0.008110916, 0.002929, 0.0},
    {710, 0.005790346, 0.002091, 0.0},
    {715, 0.004109457, 0.001484, 0.0},
    {720, 0.002899327, 0.001047, 0.0},
    {725, 0.00204919, 0.00074, 0.0},
    {730, 0.001439971, 0.00052, 0.0},
    {735, 0.0009999493, 0.0003611, 0.0},
    {740, 0.0006900786, 0.0002492, 0.0},
    {745, 0.0004760213, 0.0001719, 0.0},
    {750, 0.0003323011, 0.00012, 0.0},
    {755, 0.0002348261, 0.0000848, 0.0},
    {760, 0.0001661505, 0.00006, 0.0},
    {765, 0.000117413, 0.0000424, 0.0},
    {770, 0.00008307527, 0.00003, 0.0},
    {775, 0.00005870652, 0.0000212, 0.0},
    {780, 0.00004150994, 0.00001499, 0.0},
    {785, 0.00002935326, 0.0000106, 0.0},
    {790, 0.00002067383, 0.0000074657, 0.0},
    {795, 0.00001455977, 0.0000052578, 0.0},
    {800, 0.00001025398, 0.0000037029, 0.0},
    {805, 0.000007221456, 0.0000026078, 0.0},
    {810, 0.000005085868, 0.0000018366, 0.0},
    {815, 0.000003581652, 0.0000012934, 0.0},
    {820, 0.000002522525, 0.00000091093, 0.0},
    {825, 0.000001776509, 0.00000064153, 0.0},
    {830, 0.000001251141, 0.00000045181, 0.0},
};

constexpr double kCieFirstNm = 360.0;
constexpr double kCieStepNm = 5.0;

// Linear interpolation of `values` (sampled at strictly increasing `wl`) at x, x inside.
double interpolate(std::span<const double> wl, std::span<const double> values, double x) {
    auto it = std::upper_bound(wl.begin(), wl.end(), x);
    size_t hi = std::min<size_t>(static_cast<size_t>(it - wl.begin()), wl.size() - 1);
    size_t lo = hi == 0 ? 0 : hi - 1;
    if (hi == lo) {
        return values[lo];
    }
    double t = (x - wl[lo]) / (wl[hi] - wl[lo]);
    return values[lo] + t * (values[hi] - values[lo]);
}

}  // namespace

std::span<const CieSample> cie1931_table() {
    return kCie1931;
}

CieSample cie1931_at(double wavelength_nm) {
    constexpr size_t n = std::size(kCie1931);
    if (!(wavelength_nm >= kCieFirstNm) || wavelength_nm > kCie1931[n - 1].wavelength_nm) {
        return CieSample{wavelength_nm, 0.0, 0.0, 0.0};
    }
    double u = (wavelength_nm - kCieFirstNm) / kCieStepNm;
    size_t i = std::min(static_cast<size_t>(u), n - 2);
    double t = u - static_cast<double>(i);
    const CieSample& a = kCie1931[i];
    const CieSample& b = kCie1931[i + 1];
    return CieSample{wavelength_nm,
                     a.x_bar + t * (b.x_bar - a.x_bar),
                     a.y_bar + t * (b.y_bar - a.y_bar),
                     a.z_bar + t * (b.z_bar - a.z_bar)};
}

std::array<double, 3> xyz_to_linear_rec709(const std::array<double, 3>& xyz) {
    const auto [x, y, z] = xyz;
    return {3.2406 * x - 1.5372 * y - 0.4986 * z,
            -0.9689 * x + 1.8758 * y + 0.0415 * z,
            0.0557 * x - 0.2040 * y + 1.0570 * z};
}

std::array<double, 3> spectrum_to_rgb_average(std::span<const double> wavelengths_nm,
                                              std::span<const double> values) {
    HDR_CHECK(wavelengths_nm.size() >= 2 && wavelengths_nm.size() == values.size())
        << "need >= 2 samples and matching sizes, got " << wavelengths_nm.size() << " and "
        << values.size();
    for (size_t i = 1; i < wavelengths_nm.size(); ++i) {
        HDR_CHECK(wavelengths_nm[i] > wavelengths_nm[i - 1]) << "wavelengths must increase";
    }
    const double lo = wavelengths_nm.front();
    const double hi = wavelengths_nm.back();
    std::array<double, 3> num{0, 0, 0};
    std::array<double, 3> den{0, 0, 0};
    for (const CieSample& s : kCie1931) {
        if (s.wavelength_nm < lo || s.wavelength_nm > hi) {
            continue;
        }
        const std::array<double, 3> w = xyz_to_linear_rec709({s.x_bar, s.y_bar, s.z_bar});
        const double v = interpolate(wavelengths_nm, values, s.wavelength_nm);
        for (int k = 0; k < 3; ++k) {
            num[k] += v * w[k];
            den[k] += w[k];
        }
    }
    for (int k = 0; k < 3; ++k) {
        HDR_CHECK(den[k] > 0.0) << "spectrum range [" << lo << ", " << hi
                                << "] nm has no colour-matching weight in channel " << k;
        num[k] /= den[k];
    }
    return num;
}

}  // namespace hdr
