// SPDX-License-Identifier: MIT
#include "hdr/media/export.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <sstream>

namespace hdr::media {
namespace {

// The wavelength range both targets sample (pbrt-v4 Lambda_min/Lambda_max; Mitsuba 3's
// spectral range), where their piecewise-linear spectra must not fall to 0.
constexpr double kTargetFirstNm = 360.0;
constexpr double kTargetLastNm = 830.0;

Error invalid(const std::string& msg) {
    return make_error(ErrorCode::kInvalidArgument, "export", msg);
}

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// P_k(x) by Bonnet's recurrence.
double legendre(int k, double x) {
    double p0 = 1.0, p1 = x;
    if (k == 0) {
        return p0;
    }
    for (int n = 1; n < k; ++n) {
        const double p2 = ((2 * n + 1) * x * p1 - n * p0) / (n + 1);
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

// 2π ∫ p P_k dμ over the piecewise-linear model on nodes (mu, p), any order of the nodes.
// Five-point Gauss–Legendre per interval is exact for polynomials of degree 9 >= k + 1.
double moment(std::span<const double> mu, std::span<const double> p, int k) {
    static constexpr std::array<double, 5> x = {
        -0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    static constexpr std::array<double, 5> w = {0.2369268850561891,
                                                0.4786286704993665,
                                                0.5688888888888889,
                                                0.4786286704993665,
                                                0.2369268850561891};
    double sum = 0.0;
    for (size_t i = 0; i + 1 < mu.size(); ++i) {
        const double a = mu[i], b = mu[i + 1];
        const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
        for (size_t q = 0; q < x.size(); ++q) {
            const double m = mid + half * x[q];
            const double t = (m - a) / (b - a);
            sum += w[q] * half * (p[i] + t * (p[i + 1] - p[i])) * legendre(k, m);
        }
    }
    return 2.0 * std::numbers::pi * std::abs(sum);  // nodes may decrease: sign of dμ
}

bool valid_name(const std::string& s) {
    return std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
}

// The grid spectrum `v` with end points at 360 and 830 nm holding its first and last values.
std::vector<std::pair<double, double>> padded(const std::vector<double>& lambda,
                                              const std::vector<double>& v) {
    std::vector<std::pair<double, double>> out;
    if (lambda.front() > kTargetFirstNm) {
        out.emplace_back(kTargetFirstNm, v.front());
    }
    for (size_t i = 0; i < lambda.size(); ++i) {
        out.emplace_back(lambda[i], v[i]);
    }
    if (lambda.back() < kTargetLastNm) {
        out.emplace_back(kTargetLastNm, v.back());
    }
    return out;
}

// The Mitsuba 3 tabphase of the mean phase function `mean` on `n` regular μ nodes, with the
// forward peak above the last cell cut to the value of the node before; `cut` receives the
// mean phase function's mass above that cell minus what the table keeps there (before the
// table is renormalised).
Result<mie::PhaseTable> regular_table(const mie::PhaseTable& mean, int n, double* cut) {
    std::vector<double> theta(n), p(n);
    for (int j = 0; j < n; ++j) {  // j = 0 is μ = 1 (θ = 0): the PhaseTable's order
        const double mu = 1.0 - 2.0 * j / (n - 1);
        theta[j] = j == 0 ? 0.0 : (j == n - 1 ? std::numbers::pi : std::acos(mu));
        // μ = 1 takes the value at the next node: the peak above the last cell is cut.
        p[j] = mean.eval(j == 0 ? 1.0 - 2.0 / (n - 1) : mu);
    }
    // Mass above μ_1 in the mean table (its exact CDF at θ_1 interpolated in μ) and in the
    // table's flat last cell.
    const double mu1 = 1.0 - 2.0 / (n - 1);
    double above = 0.0;
    {
        const auto cm = mean.cos_theta();
        const auto cdf = mean.cdf();
        const auto pv = mean.values();
        for (size_t i = 0; i + 1 < cm.size(); ++i) {
            if (cm[i + 1] <= mu1) {  // the interval holding μ_1: integrate from μ_1 to cm[i]
                const double t = (mu1 - cm[i + 1]) / (cm[i] - cm[i + 1]);
                const double p_mu1 = pv[i + 1] + t * (pv[i] - pv[i + 1]);
                above = cdf[i] + 2.0 * std::numbers::pi * 0.5 * (p_mu1 + pv[i]) * (cm[i] - mu1);
                break;
            }
        }
    }
    *cut = std::max(0.0, above - 2.0 * std::numbers::pi * p[1] * (1.0 - mu1));
    return mie::PhaseTable::from_samples(std::move(theta), std::move(p));
}

std::string pbrt_text(const ExportedMedium& e, const OpticalProperties& props) {
    std::ostringstream os;
    os << "# pbrt-v4 homogeneous medium '" << e.name << "' from hdr::media (" << props.medium
       << ", " << e.wavelengths_nm.size() << " wavelengths " << num(e.wavelengths_nm.front()) << "-"
       << num(e.wavelengths_nm.back()) << " nm).\n"
       << "# Coefficients per mm (\"float scale\" 1000 for a scene in metres). The spectra are\n"
       << "# piecewise linear, with end points at 360 and 830 nm holding the edge values.\n";
    if (e.from_mie) {
        os << "# Phase: pbrt-v4 holds one Henyey-Greenstein g, which cannot hold the Mie forward\n"
           << "# peak: delta-M truncation (Wiscombe 1977) of the sigma_s-weighted mean Mie phase\n"
           << "# function with f = chi_2 = " << num(e.delta_m_fraction)
           << ", g* = (g - f)/(1 - f) = " << num(e.g) << ".\n";
    } else {
        os << "# Phase: Henyey-Greenstein, g* = sigma_s-weighted mean g = " << num(e.g) << ".\n";
    }
    os << "# sigma_s(lambda) is rescaled so that sigma_s (1 - g) and sigma_a are kept at every\n"
       << "# wavelength: sigma_s* = sigma_s (1 - g(lambda)) / (1 - g*) = (1 - f(lambda)) sigma_s.\n"
       << "# Exact in the diffusion limit; single scattering and thin layers are approximated.\n"
       << "# f(lambda) per wavelength (nm: f):";
    for (size_t i = 0; i < e.wavelengths_nm.size(); ++i) {
        os << (i % 6 == 0 ? "\n#  " : "") << " " << num(e.wavelengths_nm[i]) << ": "
           << num(e.truncation[i]);
    }
    os << "\n# Use: MediumInterface \"" << e.name << "\" \"\" on the shape that holds it.\n"
       << "MakeNamedMedium \"" << e.name << "\"\n"
       << "    \"string type\" [ \"homogeneous\" ]\n";
    auto spectrum = [&](const char* key, const std::vector<double>& v) {
        os << "    \"spectrum " << key << "\" [";
        for (const auto& [l, x] : padded(e.wavelengths_nm, v)) {
            os << " " << num(l) << " " << num(x);
        }
        os << " ]\n";
    };
    spectrum("sigma_a", e.sigma_a_per_mm);
    spectrum("sigma_s", e.sigma_s_per_mm);
    os << "    \"float scale\" [ 1 ]\n"
       << "    \"float g\" [ " << num(e.g) << " ]\n";
    return os.str();
}

std::string mitsuba_text(const ExportedMedium& e, const OpticalProperties& props) {
    std::vector<double> albedo, sigma_t;
    for (size_t i = 0; i < e.wavelengths_nm.size(); ++i) {
        sigma_t.push_back(e.sigma_s_per_mm[i] + e.sigma_a_per_mm[i]);
        albedo.push_back(sigma_t.back() > 0 ? e.sigma_s_per_mm[i] / sigma_t.back() : 0.0);
    }
    // XML comments may not hold two hyphens in a row: none below do.
    std::ostringstream os;
    os << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
       << "<!-- Mitsuba 3 homogeneous medium '" << e.name << "' from hdr::media (" << props.medium
       << ", " << e.wavelengths_nm.size() << " wavelengths " << num(e.wavelengths_nm.front())
       << " to " << num(e.wavelengths_nm.back()) << " nm).\n"
       << "     Coefficients per mm (scale 1000 for a scene in metres). The spectra are\n"
       << "     piecewise linear, with end points at 360 and 830 nm holding the edge values.\n";
    if (e.from_mie) {
        os << "     Phase: one tabphase table (regular cos theta grid, " << e.tabphase.size()
           << " nodes, cos theta = 1\n"
           << "     forward) of the sigma_s-weighted mean Mie phase function; its last cell "
              "cannot\n"
           << "     resolve the forward peak, which is cut to the value of the node before\n"
           << "     (mass " << num(e.tabphase_cut_fraction)
           << " of the phase function): delta-M truncation (Wiscombe 1977),\n"
           << "     g* = mean cosine of the table = " << num(e.g) << ".\n";
    } else {
        os << "     Phase: Henyey-Greenstein, g* = sigma_s-weighted mean g = " << num(e.g) << ".\n";
    }
    os << "     sigma_s is rescaled so that sigma_s (1 - g) and sigma_a are kept at every\n"
       << "     wavelength: sigma_s* = sigma_s (1 - g(lambda)) / (1 - g*) = (1 - f) sigma_s.\n"
       << "     Exact in the diffusion limit; single scattering and thin layers are "
          "approximated.\n"
       << "     f(lambda) per wavelength (nm: f):";
    for (size_t i = 0; i < e.wavelengths_nm.size(); ++i) {
        os << (i % 6 == 0 ? "\n      " : "") << " " << num(e.wavelengths_nm[i]) << ": "
           << num(e.truncation[i]);
    }
    os << "\n     Use: <include filename=\"...\"/>, then <ref id=\"" << e.name
       << "\" name=\"interior\"/> in the shape. -->\n"
       << "<scene version=\"3.0.0\">\n"
       << "    <medium type=\"homogeneous\" id=\"" << e.name << "\">\n";
    auto spectrum = [&](const char* key, const std::vector<double>& v) {
        os << "        <spectrum name=\"" << key << "\" value=\"";
        bool first = true;
        for (const auto& [l, x] : padded(e.wavelengths_nm, v)) {
            os << (first ? "" : ", ") << num(l) << ":" << num(x);
            first = false;
        }
        os << "\"/>\n";
    };
    spectrum("albedo", albedo);
    spectrum("sigma_t", sigma_t);
    os << "        <float name=\"scale\" value=\"1\"/>\n";
    if (e.from_mie) {
        os << "        <phase type=\"tabphase\">\n"
           << "            <string name=\"values\" value=\"";
        for (size_t i = 0; i < e.tabphase.size(); ++i) {
            os << (i ? ", " : "") << num(e.tabphase[i]);
        }
        os << "\"/>\n        </phase>\n";
    } else {
        os << "        <phase type=\"hg\">\n"
           << "            <float name=\"g\" value=\"" << num(e.g) << "\"/>\n"
           << "        </phase>\n";
    }
    os << "    </medium>\n</scene>\n";
    return os.str();
}

}  // namespace

Result<ExportFormat> parse_export_format(std::string_view name) {
    if (name == "pbrt-v4") {
        return ExportFormat::kPbrtV4;
    }
    if (name == "mitsuba3") {
        return ExportFormat::kMitsuba3;
    }
    return invalid("unknown format '" + std::string(name) + "' (valid: " + export_format_names() +
                   ")");
}

std::string export_format_names() {
    return "pbrt-v4, mitsuba3";
}

Result<void> ExportOptions::validate() const {
    if (!valid_name(name)) {
        return invalid("medium name '" + name + "' may hold only letters, digits, '_' and '-'");
    }
    if (tabphase_size < 3 || tabphase_size > 100000) {
        return invalid("tabphase size " + std::to_string(tabphase_size) + " outside [3, 100000]");
    }
    return {};
}

double legendre_moment(const mie::PhaseTable& table, int k) {
    return moment(table.cos_theta(), table.values(), std::clamp(k, 0, 8));
}

Result<mie::PhaseTable> mean_phase_table(const OpticalProperties& properties) {
    const OpticalProperties& p = properties;
    if (p.phase.empty() || p.phase.size() != p.sigma_s_per_mm.size()) {
        return invalid(p.medium + ": no phase table per wavelength");
    }
    double total = 0.0;
    for (double s : p.sigma_s_per_mm) {
        total += s;
    }
    if (!(total > 0.0)) {
        return invalid(p.medium + ": sigma_s is 0 at every wavelength");
    }
    const auto theta = p.phase.front().theta();
    std::vector<double> mean(theta.size(), 0.0);
    for (size_t k = 0; k < p.phase.size(); ++k) {
        const double w = p.sigma_s_per_mm[k] / total;
        for (size_t j = 0; j < theta.size(); ++j) {
            mean[j] += w * p.phase[k].eval(std::cos(theta[j]));
        }
    }
    return mie::PhaseTable::from_samples({theta.begin(), theta.end()}, std::move(mean));
}

Result<ExportedMedium> prepare_export(const OpticalProperties& properties,
                                      ExportFormat format,
                                      const ExportOptions& options) {
    HDR_RETURN_IF_ERROR(options.validate());
    const OpticalProperties& p = properties;
    const size_t n = p.wavelengths_nm.size();
    if (n == 0 || p.sigma_s_per_mm.size() != n || p.sigma_a_per_mm.size() != n || p.g.size() != n) {
        return invalid(p.medium + ": empty or mismatched spectra");
    }
    ExportedMedium e;
    e.name = options.name.empty() ? p.medium : options.name;
    if (e.name.empty() || !valid_name(e.name)) {
        return invalid("medium name '" + e.name +
                       "' must be non-empty and hold only letters, digits, '_' and '-'");
    }
    e.wavelengths_nm = p.wavelengths_nm;
    e.sigma_a_per_mm = p.sigma_a_per_mm;
    e.from_mie = !p.phase.empty();
    if (e.from_mie) {
        HDR_ASSIGN_OR_RETURN(const mie::PhaseTable mean, mean_phase_table(p));
        if (format == ExportFormat::kPbrtV4) {
            // δ-M with f = χ₂ (Wiscombe 1977 eq. 7 for the first two moments).
            const double chi1 = legendre_moment(mean, 1), chi2 = legendre_moment(mean, 2);
            e.delta_m_fraction = chi2;
            e.g = (chi1 - chi2) / (1.0 - chi2);
        } else {
            HDR_ASSIGN_OR_RETURN(
                const mie::PhaseTable reg,
                regular_table(mean, options.tabphase_size, &e.tabphase_cut_fraction));
            e.g = reg.g();
            // Mitsuba's order: μ from −1 to 1; the PhaseTable runs from μ = 1.
            const auto v = reg.values();
            e.tabphase.assign(v.rbegin(), v.rend());
        }
    } else {
        double ws = 0.0, wg = 0.0;
        for (size_t i = 0; i < n; ++i) {
            ws += p.sigma_s_per_mm[i];
            wg += p.sigma_s_per_mm[i] * p.g[i];
        }
        if (!(ws > 0.0)) {
            return invalid(p.medium + ": sigma_s is 0 at every wavelength");
        }
        e.g = wg / ws;
    }
    if (!(std::abs(e.g) < 1.0)) {
        return invalid(p.medium + ": the exported phase function's g* = " + num(e.g) +
                       " is not in (-1, 1)");
    }
    for (size_t i = 0; i < n; ++i) {
        const double s = p.sigma_s_per_mm[i] * (1.0 - p.g[i]) / (1.0 - e.g);
        e.sigma_s_per_mm.push_back(s);
        e.truncation.push_back((p.g[i] - e.g) / (1.0 - e.g));
    }
    return e;
}

Result<std::string> export_medium(const OpticalProperties& properties,
                                  ExportFormat format,
                                  const ExportOptions& options) {
    HDR_ASSIGN_OR_RETURN(const ExportedMedium e, prepare_export(properties, format, options));
    return format == ExportFormat::kPbrtV4 ? pbrt_text(e, properties) : mitsuba_text(e, properties);
}

}  // namespace hdr::media
