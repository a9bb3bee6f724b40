// SPDX-License-Identifier: MIT
#include "hdr/render/sampled_spectrum.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "hdr/core/cie.h"

namespace hdr::render {
namespace {

constexpr float kRange = kLambdaMax - kLambdaMin;

std::array<double, 3> cie_xyz_exact(double l) {
    CieSample c = cie1931_at(l);
    return {c.x_bar, c.y_bar, c.z_bar};
}

// Uncorrected partition of unity: blue below ~490 nm, red above ~590 nm, green between.
Eigen::Vector3d raw_basis(double l) {
    double blue = 1.0 / (1.0 + std::exp((l - 490.0) / 8.0));
    double red = 1.0 / (1.0 + std::exp(-(l - 590.0) / 8.0));
    return {red, 1.0 - red - blue, blue};
}

// Tables of rgb_matching and rgb_basis at kStep nm, built once: the per-path cost is then a
// lerp instead of a dozen exp() calls. Built by midpoint quadrature with the same step, so
// the basis correction is consistent with the matching functions to ~1e-6.
constexpr double kStep = 0.25;
constexpr int kTable = static_cast<int>(kRange / kStep) + 1;

struct Tables {
    std::vector<std::array<float, 3>> match;
    std::vector<std::array<float, 3>> basis;
    std::vector<double> pdf;  // wavelength_pdf at the nodes (piecewise linear)
    std::vector<double> cdf;  // its integral (trapezoid, exact for the linear model)

    Tables() : match(kTable), basis(kTable), pdf(kTable), cdf(kTable) {
        double y_integral = 0.0;
        std::vector<Eigen::Vector3d> m(kTable);
        for (int i = 0; i < kTable; ++i) {
            auto c = cie_xyz_exact(kLambdaMin + i * kStep);
            auto rgb = xyz_to_linear_rec709(c);
            m[i] = Eigen::Vector3d(rgb[0], rgb[1], rgb[2]);
            y_integral += c[1] * kStep * ((i == 0 || i == kTable - 1) ? 0.5 : 1.0);
        }
        // M(i, j) = ∫ rgb_match_i b_j dλ (trapezoid): the RGB of basis function j.
        Eigen::Matrix3d big_m = Eigen::Matrix3d::Zero();
        for (int i = 0; i < kTable; ++i) {
            m[i] /= y_integral;
            double w = kStep * ((i == 0 || i == kTable - 1) ? 0.5 : 1.0);
            big_m += w * m[i] * raw_basis(kLambdaMin + i * kStep).transpose();
        }
        Eigen::Matrix3d inv = big_m.inverse();
        for (int i = 0; i < kTable; ++i) {
            Eigen::Vector3d b = inv.transpose() * raw_basis(kLambdaMin + i * kStep);
            for (int c = 0; c < 3; ++c) {
                match[i][c] = static_cast<float>(m[i][c]);
                basis[i][c] = static_cast<float>(b[c]);
            }
            pdf[i] = std::abs(m[i][0]) + std::abs(m[i][1]) + std::abs(m[i][2]);
        }
        double peak = *std::max_element(pdf.begin(), pdf.end());
        for (double& v : pdf) {
            v += 0.02 * peak;
        }
        cdf[0] = 0.0;
        for (int i = 1; i < kTable; ++i) {
            cdf[i] = cdf[i - 1] + 0.5 * (pdf[i] + pdf[i - 1]) * kStep;
        }
        double total = cdf.back();
        for (int i = 0; i < kTable; ++i) {
            pdf[i] /= total;
            cdf[i] /= total;
        }
    }
};

const Tables& tables() {
    static const Tables t;
    return t;
}

std::array<float, 3> lookup(const std::vector<std::array<float, 3>>& table, float lambda) {
    float x = (lambda - kLambdaMin) / static_cast<float>(kStep);
    if (x <= 0.0f) {
        return table.front();
    }
    if (x >= kTable - 1) {
        return table.back();
    }
    int i = static_cast<int>(x);
    float t = x - i;
    const auto& a = table[i];
    const auto& b = table[i + 1];
    return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}

}  // namespace

float wavelength_pdf(float lambda_nm) {
    const Tables& t = tables();
    double x = (lambda_nm - kLambdaMin) / kStep;
    if (x <= 0.0)
        return static_cast<float>(t.pdf.front());
    if (x >= kTable - 1)
        return static_cast<float>(t.pdf.back());
    int i = static_cast<int>(x);
    double f = x - i;
    return static_cast<float>(t.pdf[i] + f * (t.pdf[i + 1] - t.pdf[i]));
}

float sample_wavelength_pdf(float u) {
    const Tables& t = tables();
    double target = std::clamp(static_cast<double>(u), 0.0, 1.0);
    auto it = std::upper_bound(t.cdf.begin(), t.cdf.end(), target);
    int i = std::clamp(static_cast<int>(it - t.cdf.begin()) - 1, 0, kTable - 2);
    // Invert the quadratic CDF of the linear pdf piece (as TabulatedPhase::sample).
    double p0 = t.pdf[i], p1 = t.pdf[i + 1];
    double a = 0.5 * (p1 - p0) / kStep;
    double rest = target - t.cdf[i];
    double s = std::abs(a) < 1e-15
                   ? rest / p0
                   : 2.0 * rest / (p0 + std::sqrt(std::max(0.0, p0 * p0 + 4.0 * a * rest)));
    double l = kLambdaMin + (i + std::clamp(s / kStep, 0.0, 1.0)) * kStep;
    return static_cast<float>(std::min(l, static_cast<double>(kLambdaMax) - 1e-3));
}

SampledSpectrum sample_wavelengths(float u) {
    SampledSpectrum l;
    constexpr float kDelta = kRange / kPathWavelengths;
    for (int i = 0; i < kPathWavelengths; ++i) {
        float v = u * kRange + i * kDelta;
        if (v >= kRange) {
            v -= kRange;
        }
        l[i] = kLambdaMin + v;
    }
    return l;
}

std::array<float, 3> cie_xyz(float lambda_nm) {
    auto c = cie_xyz_exact(lambda_nm);
    return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

std::array<float, 3> rgb_matching(float lambda_nm) {
    return lookup(tables().match, lambda_nm);
}

std::array<float, 3> rgb_basis(float lambda_nm) {
    return lookup(tables().basis, lambda_nm);
}

SpectralBasis::SpectralBasis(const SampledSpectrum& lambdas) {
    for (int i = 0; i < kPathWavelengths; ++i) {
        auto v = rgb_basis(lambdas[i]);
        r[i] = v[0];
        g[i] = v[1];
        b[i] = v[2];
    }
}

SampledSpectrum rgb_to_spectrum(const std::array<float, 3>& rgb, const SampledSpectrum& lambdas) {
    return SpectralBasis(lambdas)(rgb[0], rgb[1], rgb[2]);
}

std::array<float, 3> spectrum_to_rgb(const SampledSpectrum& value,
                                     const SampledSpectrum& lambdas,
                                     float hero_pdf) {
    std::array<float, 3> out{0.0f, 0.0f, 0.0f};
    const float w = 1.0f / (kPathWavelengths * hero_pdf);
    for (int i = 0; i < kPathWavelengths; ++i) {
        auto m = rgb_matching(lambdas[i]);
        for (int c = 0; c < 3; ++c) {
            out[c] += value[i] * m[c] * w;
        }
    }
    return out;
}

}  // namespace hdr::render
