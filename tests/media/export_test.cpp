// SPDX-License-Identifier: MIT
// Export of media for pbrt-v4 and Mitsuba 3 (hdr/media/export.h): the values against
// independent computations from the OpticalProperties (moments by fine quadrature in θ, the
// δ-M scaling of every wavelength), and the written pbrt-v4 text parsed back by a small
// tokenizer of its scene syntax. (tests/media/export_check.py parses the CLI's files, the
// Mitsuba XML with xml.etree.)

#include "hdr/media/export.h"

#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace hdr::media {
namespace {

constexpr double kPi = std::numbers::pi;

// A Mie-like phase function on the θ grid of hdr::mie (dense near 0): HG(g) plus a narrow
// forward (diffraction-like) lobe exp(−(θ/w)²) of weight `peak` of the total.
mie::PhaseTable peaked_table(double g, double peak, double w) {
    std::vector<double> theta = mie::PhaseTable::make_theta_grid({2048, 2.0});
    std::vector<double> p;
    const double lobe_norm = 1.0 / (kPi * w * w);  // ∫ exp(−(θ/w)²) dω ≈ π w² for small w
    for (double t : theta) {
        const double mu = std::cos(t);
        const double hg = (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * mu, 1.5));
        p.push_back((1 - peak) * hg + peak * lobe_norm * std::exp(-(t / w) * (t / w)));
    }
    return std::move(mie::PhaseTable::from_samples(theta, p)).value();
}

OpticalProperties synthetic(bool with_tables) {
    OpticalProperties p;
    p.medium = "testmilk";
    p.wavelengths_nm = {450, 550, 650};
    p.sigma_s_per_mm = {90, 60, 40};
    p.sigma_a_per_mm = {0.004, 0.002, 0.003};
    if (with_tables) {
        p.phase = {peaked_table(0.6, 0.5, 0.02),
                   peaked_table(0.65, 0.45, 0.025),
                   peaked_table(0.7, 0.4, 0.03)};
        for (const auto& t : p.phase) {
            p.g.push_back(t.g());
        }
    } else {
        p.g = {0.8, 0.85, 0.9};
    }
    for (size_t i = 0; i < 3; ++i) {
        p.sigma_t_per_mm.push_back(p.sigma_s_per_mm[i] + p.sigma_a_per_mm[i]);
    }
    return p;
}

double legendre_p(int k, double x) {
    switch (k) {
        case 0:
            return 1;
        case 1:
            return x;
        default:
            return 0.5 * (3 * x * x - 1);
    }
}

// 2π ∫ p(cos θ) P_k(cos θ) sin θ dθ by the midpoint rule on a fine grid in θ² (dense at 0),
// evaluating `p` — independent of legendre_moment's Gauss rule on the nodes.
template <typename P>
double moment_by_quadrature(const P& p, int k) {
    const int n = 400000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double s0 = double(i) / n, s1 = double(i + 1) / n;
        const double t0 = kPi * s0 * s0, t1 = kPi * s1 * s1, t = 0.5 * (t0 + t1);
        sum += p(std::cos(t)) * legendre_p(k, std::cos(t)) * std::sin(t) * (t1 - t0);
    }
    return 2 * kPi * sum;
}

TEST(Export, LegendreMomentsMatchQuadratureAndHg) {
    const mie::PhaseTable t = peaked_table(0.7, 0.4, 0.03);
    auto p = [&](double mu) { return t.eval(mu); };
    EXPECT_NEAR(legendre_moment(t, 0), 1.0, 1e-12);
    EXPECT_NEAR(legendre_moment(t, 1), t.g(), 1e-9);
    EXPECT_NEAR(legendre_moment(t, 2), moment_by_quadrature(p, 2), 2e-5);
    // Pure HG: χ_k = g^k (Henyey & Greenstein 1941), to the table's resolution.
    const mie::PhaseTable hg = peaked_table(0.8, 0.0, 1.0);
    EXPECT_NEAR(legendre_moment(hg, 1), 0.8, 1e-4);
    EXPECT_NEAR(legendre_moment(hg, 2), 0.64, 1e-4);
}

TEST(Export, PbrtIsDeltaMOfTheMeanPhaseAndKeepsReducedScattering) {
    const OpticalProperties props = synthetic(true);
    auto e = prepare_export(props, ExportFormat::kPbrtV4);
    ASSERT_TRUE(e.ok()) << e.error();
    // The σ_s-weighted mean phase function, evaluated here from the tables.
    const double total = 90 + 60 + 40;
    auto mean = [&](double mu) {
        double v = 0;
        for (size_t i = 0; i < 3; ++i) {
            v += props.sigma_s_per_mm[i] / total * props.phase[i].eval(mu);
        }
        return v;
    };
    const double chi1 = moment_by_quadrature(mean, 1), chi2 = moment_by_quadrature(mean, 2);
    EXPECT_NEAR(e->delta_m_fraction, chi2, 1e-4);
    EXPECT_NEAR(e->g, (chi1 - chi2) / (1 - chi2), 5e-4);  // Wiscombe 1977 δ-M, f = χ₂
    EXPECT_LT(e->g, props.g.front());                     // the peak is truncated
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ(e->sigma_a_per_mm[i], props.sigma_a_per_mm[i]);
        EXPECT_NEAR(e->sigma_s_per_mm[i] * (1 - e->g),
                    props.sigma_s_per_mm[i] * (1 - props.g[i]),
                    1e-12 * props.sigma_s_per_mm[i]);
        EXPECT_NEAR(e->truncation[i], 1 - e->sigma_s_per_mm[i] / props.sigma_s_per_mm[i], 1e-12);
    }
    EXPECT_TRUE(e->tabphase.empty());
}

// pbrt-v4 scene text: a directive, then "type name" [ values ] pairs ('#' comments).
struct PbrtParam {
    std::string type;
    std::vector<std::string> values;
};

std::map<std::string, PbrtParam> parse_pbrt(const std::string& text,
                                            std::string* directive,
                                            std::string* name) {
    std::vector<std::string> tok;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        line = line.substr(0, line.find('#'));
        for (size_t i = 0; i < line.size();) {
            const char c = line[i];
            if (std::isspace(static_cast<unsigned char>(c))) {
                ++i;
            } else if (c == '"') {
                const size_t j = line.find('"', i + 1);
                tok.push_back(line.substr(i, j - i + 1));
                i = j + 1;
            } else if (c == '[' || c == ']') {
                tok.emplace_back(1, c);
                ++i;
            } else {
                size_t j = i;
                while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j])) &&
                       line[j] != '[' && line[j] != ']' && line[j] != '"') {
                    ++j;
                }
                tok.push_back(line.substr(i, j - i));
                i = j;
            }
        }
    }
    auto unquote = [](const std::string& s) {
        return s.size() >= 2 && s.front() == '"' ? s.substr(1, s.size() - 2) : s;
    };
    std::map<std::string, PbrtParam> out;
    if (tok.size() < 2) {
        return out;
    }
    *directive = tok[0];
    *name = unquote(tok[1]);
    for (size_t i = 2; i + 1 < tok.size();) {
        std::istringstream decl(unquote(tok[i]));
        PbrtParam p;
        std::string key;
        decl >> p.type >> key;
        EXPECT_EQ(tok[i + 1], "[") << tok[i];
        size_t j = i + 2;
        for (; j < tok.size() && tok[j] != "]"; ++j) {
            p.values.push_back(unquote(tok[j]));
        }
        out[key] = p;
        i = j + 1;
    }
    return out;
}

TEST(Export, PbrtTextParsesBackToTheValues) {
    const OpticalProperties props = synthetic(true);
    ExportOptions o;
    o.name = "glass_milk";
    auto text = export_medium(props, ExportFormat::kPbrtV4, o);
    ASSERT_TRUE(text.ok()) << text.error();
    auto e = prepare_export(props, ExportFormat::kPbrtV4, o);
    ASSERT_TRUE(e.ok());
    std::string directive, name;
    auto params = parse_pbrt(*text, &directive, &name);
    EXPECT_EQ(directive, "MakeNamedMedium");
    EXPECT_EQ(name, "glass_milk");
    ASSERT_EQ(params.count("type"), 1u);
    EXPECT_EQ(params["type"].type, "string");
    EXPECT_EQ(params["type"].values, std::vector<std::string>{"homogeneous"});
    EXPECT_EQ(params["scale"].values, std::vector<std::string>{"1"});
    ASSERT_EQ(params["g"].values.size(), 1u);
    EXPECT_NEAR(std::stod(params["g"].values[0]), e->g, 1e-8);
    for (const char* key : {"sigma_a", "sigma_s"}) {
        const auto& v = params[key].values;
        EXPECT_EQ(params[key].type, "spectrum");
        ASSERT_EQ(v.size(), 2u * 5) << key;  // 360, the three grid wavelengths, 830
        const std::vector<double>& ref =
            std::string(key) == "sigma_a" ? props.sigma_a_per_mm : e->sigma_s_per_mm;
        EXPECT_EQ(std::stod(v[0]), 360.0);
        EXPECT_EQ(std::stod(v[8]), 830.0);
        EXPECT_NEAR(std::stod(v[1]), ref[0], 1e-8 * ref[0]);  // clamped end points
        EXPECT_NEAR(std::stod(v[9]), ref[2], 1e-8 * ref[2]);
        for (size_t i = 0; i < 3; ++i) {
            EXPECT_EQ(std::stod(v[2 + 2 * i]), props.wavelengths_nm[i]);
            EXPECT_NEAR(std::stod(v[3 + 2 * i]), ref[i], 1e-8 * ref[i]) << key << " " << i;
        }
    }
    EXPECT_NE(text->find("delta-M"), std::string::npos);  // the file says what it did
}

TEST(Export, MitsubaTableIsTheMeanPhaseWithThePeakCut) {
    const OpticalProperties props = synthetic(true);
    ExportOptions o;
    o.tabphase_size = 101;
    auto e = prepare_export(props, ExportFormat::kMitsuba3, o);
    ASSERT_TRUE(e.ok()) << e.error();
    auto mp = mean_phase_table(props);
    ASSERT_TRUE(mp.ok());
    const auto& v = e->tabphase;
    ASSERT_EQ(v.size(), 101u);
    // Normalised as Mitsuba normalises (linear in μ on the regular grid), with mean cosine g*.
    const double h = 2.0 / 100;
    double mass = 0, mean = 0;
    for (int i = 0; i < 100; ++i) {
        const double a = -1 + i * h;
        mass += 0.5 * (v[i] + v[i + 1]) * h;
        mean += v[i] * (a * h + h * h / 2) + (v[i + 1] - v[i]) * (a * h / 2 + h * h / 3);
    }
    EXPECT_NEAR(2 * kPi * mass, 1.0, 1e-9);
    EXPECT_NEAR(mean / mass, e->g, 1e-9);
    // The nodes hold the mean phase function up to one scale; the last is cut to the one before.
    const double scale = v[50] / mp->eval(0.0);
    for (int i : {0, 25, 75, 99}) {
        EXPECT_NEAR(v[i], scale * mp->eval(-1 + i * h), 1e-9 * v[i]) << i;
    }
    EXPECT_EQ(v[100], v[99]);
    // The cut mass: the mean's mass above the last cell less the flat cell it keeps.
    double above = 0;
    const int m = 20000;
    for (int j = 0; j < m; ++j) {
        above += mp->eval(1 - h + (j + 0.5) * h / m) * h / m;
    }
    above *= 2 * kPi;
    EXPECT_NEAR(e->tabphase_cut_fraction, above - 2 * kPi * mp->eval(1 - h) * h, 1e-4);
    EXPECT_GT(e->tabphase_cut_fraction, 0.3);  // most of the 40–50 % lobe
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(e->sigma_s_per_mm[i] * (1 - e->g),
                    props.sigma_s_per_mm[i] * (1 - props.g[i]),
                    1e-12 * props.sigma_s_per_mm[i]);
    }
    auto text = export_medium(props, ExportFormat::kMitsuba3, o);
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text->find("<phase type=\"tabphase\">"), std::string::npos);
    // XML forbids "--" inside a comment.
    const size_t open = text->find("<!--") + 4, close = text->find("-->");
    EXPECT_EQ(text->substr(open, close - open).find("--"), std::string::npos);
}

TEST(Export, HenyeyGreensteinMediaUseTheWeightedMeanG) {
    OpticalProperties props = synthetic(false);
    auto e = prepare_export(props, ExportFormat::kPbrtV4);
    ASSERT_TRUE(e.ok()) << e.error();
    EXPECT_NEAR(e->g, (90 * 0.8 + 60 * 0.85 + 40 * 0.9) / 190, 1e-12);
    auto text = export_medium(props, ExportFormat::kMitsuba3);
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text->find("<phase type=\"hg\">"), std::string::npos);
    // A wavelength-independent g is held exactly: no rescaling.
    props.g = {0.85, 0.85, 0.85};
    e = prepare_export(props, ExportFormat::kMitsuba3);
    ASSERT_TRUE(e.ok());
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(e->sigma_s_per_mm[i], props.sigma_s_per_mm[i], 1e-12 * 90);
        EXPECT_NEAR(e->truncation[i], 0.0, 1e-12);
    }
}

TEST(Export, BadInputsAreErrors) {
    EXPECT_EQ(parse_export_format("blender").error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(parse_export_format("blender").error().message.find("pbrt-v4, mitsuba3"),
              std::string::npos);
    ExportOptions o;
    o.name = "a b";
    EXPECT_FALSE(prepare_export(synthetic(false), ExportFormat::kPbrtV4, o).ok());
    o = {};
    o.tabphase_size = 2;
    EXPECT_FALSE(prepare_export(synthetic(true), ExportFormat::kMitsuba3, o).ok());
    OpticalProperties p = synthetic(false);
    p.sigma_a_per_mm.pop_back();
    EXPECT_FALSE(prepare_export(p, ExportFormat::kPbrtV4).ok());
    p = synthetic(false);
    p.sigma_s_per_mm = {0, 0, 0};
    auto r = prepare_export(p, ExportFormat::kPbrtV4);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("sigma_s is 0"), std::string::npos);
}

}  // namespace
}  // namespace hdr::media
