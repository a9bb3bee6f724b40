// SPDX-License-Identifier: MIT
#include "hdr/media/optical_properties.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "hdr/core/cie.h"
#include "hdr/media/materials.h"

namespace hdr::media {
namespace {

constexpr double kTolNm = 1e-9;

// RGB averages need weights with a positive sum in every channel; a grid covering 450-650 nm
// guarantees that for the Rec.709 weights (checked in tests/media).
constexpr double kRgbMinCoverLoNm = 450.0;
constexpr double kRgbMinCoverHiNm = 650.0;

Error invalid(const std::string& msg) {
    return make_error(ErrorCode::kInvalidArgument, "", msg);
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

void append_json_number(std::ostringstream& os, double v) {
    if (!std::isfinite(v)) {
        os << "null";
        return;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    os << buf;
}

template <typename Range>
void append_json_array(std::ostringstream& os, const Range& values) {
    os << '[';
    bool first = true;
    for (double v : values) {
        if (!first) {
            os << ", ";
        }
        first = false;
        append_json_number(os, v);
    }
    os << ']';
}

}  // namespace

Result<void> MediumOptions::validate() const {
    if (!std::isfinite(first_nm) || first_nm < kMinWavelengthNm - kTolNm ||
        first_nm > kMaxWavelengthNm + kTolNm) {
        return invalid("first wavelength " + fmt(first_nm) + " nm outside [" +
                       fmt(kMinWavelengthNm) + ", " + fmt(kMaxWavelengthNm) +
                       "] nm (the range of the measured data)");
    }
    if (!std::isfinite(last_nm) || last_nm < first_nm - kTolNm ||
        last_nm > kMaxWavelengthNm + kTolNm) {
        return invalid("last wavelength " + fmt(last_nm) + " nm outside [first = " + fmt(first_nm) +
                       ", " + fmt(kMaxWavelengthNm) + "] nm");
    }
    if (!std::isfinite(step_nm) || step_nm <= 0.0) {
        return invalid("wavelength step " + fmt(step_nm) + " nm must be > 0");
    }
    if ((last_nm - first_nm) / step_nm > 4000.0) {
        return invalid("wavelength step " + fmt(step_nm) + " nm gives more than 4001 wavelengths");
    }
    if (!std::isfinite(size_step_scale) || size_step_scale <= 0.0 || size_step_scale > 64.0) {
        return invalid("size step scale " + fmt(size_step_scale) + " outside (0, 64]");
    }
    if (!std::isfinite(max_dx) || max_dx <= 0.0 || max_dx > 5.0) {
        return invalid("max_dx " + fmt(max_dx) + " outside (0, 5]");
    }
    if (phase_tables) {
        HDR_RETURN_IF_ERROR(phase.validate());
        if (!std::isfinite(phase_max_dx) || phase_max_dx <= 0.0 || phase_max_dx > 20.0) {
            return invalid("phase_max_dx " + fmt(phase_max_dx) + " outside (0, 20]");
        }
    }
    if (threads < 0) {
        return invalid("threads " + std::to_string(threads) + " must be >= 0");
    }
    return {};
}

std::vector<double> MediumOptions::wavelengths_nm() const {
    std::vector<double> out;
    // Index-based, so that 375 + 16 * 25 lands on 775 without accumulated rounding.
    for (int i = 0;; ++i) {
        double wl = first_nm + i * step_nm;
        if (wl > last_nm + 1e-6) {
            break;
        }
        out.push_back(std::min(wl, kMaxWavelengthNm));
    }
    return out;
}

double OpticalProperties::real_index_near(double nm) const {
    if (wavelengths_nm.empty() || bulk_index.size() != wavelengths_nm.size()) {
        return 1.0;
    }
    size_t best = 0;
    for (size_t i = 1; i < wavelengths_nm.size(); ++i) {
        if (std::abs(wavelengths_nm[i] - nm) < std::abs(wavelengths_nm[best] - nm)) {
            best = i;
        }
    }
    return bulk_index[best].real();
}

std::vector<double> OpticalProperties::species_sigma_s(const std::string& name) const {
    std::vector<double> out(wavelengths_nm.size(), 0.0);
    for (size_t i = 0; i < species.size() && i < out.size(); ++i) {
        for (const auto& s : species[i]) {
            if (s.name == name) {
                out[i] = s.sigma_s;
            }
        }
    }
    return out;
}

std::vector<double> OpticalProperties::species_sigma_a(const std::string& name) const {
    std::vector<double> out(wavelengths_nm.size(), 0.0);
    for (size_t i = 0; i < species.size() && i < out.size(); ++i) {
        for (const auto& s : species[i]) {
            if (s.name == name) {
                out[i] = s.sigma_t - s.sigma_s;
            }
        }
    }
    return out;
}

std::string OpticalProperties::to_string() const {
    std::ostringstream os;
    os << medium << "\n";
    char line[160];
    std::snprintf(line,
                  sizeof line,
                  "%8s %12s %12s %12s %8s %10s\n",
                  "lambda",
                  "sigma_s",
                  "sigma_a",
                  "sigma_t",
                  "g",
                  "n");
    os << line;
    for (size_t i = 0; i < wavelengths_nm.size(); ++i) {
        std::snprintf(line,
                      sizeof line,
                      "%8.1f %12.5g %12.5g %12.5g %8.4f %10.5f\n",
                      wavelengths_nm[i],
                      sigma_s_per_mm[i],
                      sigma_a_per_mm[i],
                      sigma_t_per_mm[i],
                      g[i],
                      bulk_index[i].real());
        os << line;
    }
    const char* names[3] = {"R", "G", "B"};
    for (int k = 0; k < 3; ++k) {
        std::snprintf(line,
                      sizeof line,
                      "%8s %12.5g %12.5g %12.5g %8.4f\n",
                      names[k],
                      rgb_sigma_s[k],
                      rgb_sigma_a[k],
                      rgb_sigma_t[k],
                      rgb_g[k]);
        os << line;
    }
    os << "(1/mm; RGB: CIE 1931 weighted, Rec.709 primaries)\n";
    return os.str();
}

std::string to_json(const OpticalProperties& p) {
    std::ostringstream os;
    os << "{\n";
    os << "  \"medium\": \"" << p.medium << "\",\n";
    os << "  \"wavelengths_nm\": ";
    append_json_array(os, p.wavelengths_nm);
    os << ",\n  \"sigma_s_per_mm\": ";
    append_json_array(os, p.sigma_s_per_mm);
    os << ",\n  \"sigma_a_per_mm\": ";
    append_json_array(os, p.sigma_a_per_mm);
    os << ",\n  \"sigma_t_per_mm\": ";
    append_json_array(os, p.sigma_t_per_mm);
    os << ",\n  \"g\": ";
    append_json_array(os, p.g);
    os << ",\n  \"rgb\": {\"sigma_s_per_mm\": ";
    append_json_array(os, p.rgb_sigma_s);
    os << ", \"sigma_a_per_mm\": ";
    append_json_array(os, p.rgb_sigma_a);
    os << ", \"g\": ";
    append_json_array(os, p.rgb_g);
    os << "}\n}\n";
    return os.str();
}

Result<OpticalProperties> compute_medium(const std::string& medium,
                                         const mie::ComplexSpectrum& host,
                                         const std::vector<mie::ParticleType>& particles,
                                         const MediumOptions& options,
                                         const ProgressFn& progress) {
    if (auto v = options.validate(); !v.ok()) {
        return v.error().with_context(medium);
    }
    mie::BulkOptions bulk;
    bulk.quadrature.max_dx = options.max_dx * options.size_step_scale;
    bulk.phase_max_dx = options.phase_max_dx * options.size_step_scale;
    bulk.phase_table = options.phase_tables;
    bulk.phase = options.phase;
    bulk.threads = options.threads;

    OpticalProperties out;
    out.medium = medium;
    out.wavelengths_nm = options.wavelengths_nm();
    const size_t n = out.wavelengths_nm.size();
    out.sigma_s_per_mm.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        const double wl_nm = out.wavelengths_nm[i];
        auto r = mie::compute_bulk(host, particles, wl_nm * 1e-3, bulk);
        if (!r.ok()) {
            return r.error().with_context(medium + ": " + fmt(wl_nm) + " nm");
        }
        mie::BulkProperties& b = *r;
        out.sigma_s_per_mm.push_back(b.sigma_s);
        out.sigma_a_per_mm.push_back(b.sigma_a);
        out.sigma_t_per_mm.push_back(b.sigma_t);
        out.g.push_back(b.g);
        out.bulk_index.push_back(b.bulk_index);
        out.host_absorption_per_mm.push_back(b.host_absorption);
        out.max_rel_error_estimate = std::max(out.max_rel_error_estimate, b.rel_error_estimate);
        out.species.push_back(std::move(b.species));
        if (b.phase) {
            out.phase.push_back(std::move(*b.phase));
        }
        if (progress) {
            progress(static_cast<double>(i + 1) / static_cast<double>(n));
        }
    }

    const bool rgb_ok = n >= 2 && out.wavelengths_nm.front() <= kRgbMinCoverLoNm + kTolNm &&
                        out.wavelengths_nm.back() >= kRgbMinCoverHiNm - kTolNm;
    if (rgb_ok) {
        out.rgb_sigma_s = spectrum_to_rgb_average(out.wavelengths_nm, out.sigma_s_per_mm);
        out.rgb_sigma_a = spectrum_to_rgb_average(out.wavelengths_nm, out.sigma_a_per_mm);
        out.rgb_sigma_t = spectrum_to_rgb_average(out.wavelengths_nm, out.sigma_t_per_mm);
        std::vector<double> sg(n);
        for (size_t i = 0; i < n; ++i) {
            sg[i] = out.sigma_s_per_mm[i] * out.g[i];
        }
        for (auto* rgb : {&out.rgb_sigma_s, &out.rgb_sigma_a, &out.rgb_sigma_t}) {
            for (double& c : *rgb) {
                if (c < 0.0) {
                    c = 0.0;
                    out.rgb_floored = true;
                }
            }
        }
        const auto rgb_sg = spectrum_to_rgb_average(out.wavelengths_nm, sg);
        for (int k = 0; k < 3; ++k) {
            out.rgb_g[k] = out.rgb_sigma_s[k] != 0.0 ? rgb_sg[k] / out.rgb_sigma_s[k] : 0.0;
        }
    } else {
        constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
        out.rgb_sigma_s = out.rgb_sigma_a = out.rgb_sigma_t = out.rgb_g = {kNan, kNan, kNan};
    }
    return out;
}

}  // namespace hdr::media
