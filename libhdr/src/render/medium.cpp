// SPDX-License-Identifier: MIT
#include "hdr/render/medium.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "grid_impl.h"

namespace hdr::render {

Result<void> Medium::validate(const std::vector<float>& lambda,
                              const std::vector<float>& s,
                              const std::vector<float>& a,
                              size_t phase_count) {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "medium", what);
    };
    if (lambda.empty() || s.size() != lambda.size() || a.size() != lambda.size() ||
        phase_count != lambda.size()) {
        return bad("wavelength, sigma_s, sigma_a and phase arrays must be non-empty and match");
    }
    for (size_t i = 0; i < lambda.size(); ++i) {
        if (i > 0 && !(lambda[i] > lambda[i - 1])) {
            return bad("wavelengths must be strictly increasing");
        }
        if (!std::isfinite(s[i]) || !std::isfinite(a[i]) || s[i] < 0.0f || a[i] < 0.0f) {
            return bad("coefficients must be finite and >= 0 (index " + std::to_string(i) + ")");
        }
    }
    return {};
}

Result<Medium> Medium::create_hg(std::vector<float> lambda_nm,
                                 std::vector<float> sigma_s,
                                 std::vector<float> sigma_a,
                                 std::vector<float> g) {
    HDR_RETURN_IF_ERROR(validate(lambda_nm, sigma_s, sigma_a, g.size()));
    for (float gi : g) {
        if (!(std::abs(gi) < 1.0f)) {
            return make_error(ErrorCode::kInvalidArgument,
                              "medium",
                              "HG asymmetry g must lie in (-1, 1), got " + std::to_string(gi));
        }
    }
    Medium m;
    m.lambda_ = std::move(lambda_nm);
    m.sigma_s_ = std::move(sigma_s);
    m.sigma_a_ = std::move(sigma_a);
    m.g_ = std::move(g);
    return m;
}

Result<Medium> Medium::create_tabulated(std::vector<float> lambda_nm,
                                        std::vector<float> sigma_s,
                                        std::vector<float> sigma_a,
                                        std::vector<TabulatedPhase> phase) {
    HDR_RETURN_IF_ERROR(validate(lambda_nm, sigma_s, sigma_a, phase.size()));
    Medium m;
    m.lambda_ = std::move(lambda_nm);
    m.sigma_s_ = std::move(sigma_s);
    m.sigma_a_ = std::move(sigma_a);
    for (const TabulatedPhase& p : phase) {
        m.g_.push_back(static_cast<float>(p.mean_cosine()));
    }
    m.phase_ = std::move(phase);
    if (auto set = PhaseTableSet::create(m.phase_); set.ok()) {
        m.phase_set_ = std::make_shared<const PhaseTableSet>(std::move(*set));
    }
    return m;
}

Result<Medium> Medium::from_properties(const media::OpticalProperties& properties) {
    const media::OpticalProperties& p = properties;
    std::vector<float> l, ss, sa, g;
    for (size_t i = 0; i < p.wavelengths_nm.size(); ++i) {
        l.push_back(static_cast<float>(p.wavelengths_nm[i]));
        ss.push_back(static_cast<float>(p.sigma_s_per_mm[i]));
        sa.push_back(static_cast<float>(p.sigma_a_per_mm[i]));
        g.push_back(static_cast<float>(p.g[i]));
    }
    Result<Medium> m = p.phase.empty() ? create_hg(l, ss, sa, g) : create_mie(l, ss, sa, p.phase);
    if (!m.ok()) {
        return m.error().with_context(p.medium);
    }
    return m;
}

Result<Medium> Medium::create_mie(std::vector<float> lambda_nm,
                                  std::vector<float> sigma_s,
                                  std::vector<float> sigma_a,
                                  std::span<const mie::PhaseTable> phase) {
    std::vector<TabulatedPhase> tables;
    for (size_t i = 0; i < phase.size(); ++i) {
        auto t = TabulatedPhase::from_mie(phase[i]);
        if (!t.ok()) {
            return t.error().with_context("medium: phase table " + std::to_string(i));
        }
        tables.push_back(std::move(*t));
    }
    return create_tabulated(
        std::move(lambda_nm), std::move(sigma_s), std::move(sigma_a), std::move(tables));
}

Medium Medium::grey(float sigma_s, float sigma_a, float g) {
    return std::move(create_hg({550.0f}, {sigma_s}, {sigma_a}, {g})).value();
}

Medium Medium::similarity() const {
    Medium m;
    m.lambda_ = lambda_;
    m.sigma_a_ = sigma_a_;
    for (size_t i = 0; i < lambda_.size(); ++i) {
        m.sigma_s_.push_back(sigma_s_[i] * (1.0f - g_[i]));
    }
    m.g_.assign(lambda_.size(), 0.0f);
    return m;
}

Result<Medium> Medium::delta_m(double f) const {
    if (!tabulated()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "delta-M",
                          "needs a tabulated (e.g. Mie) phase function; a Henyey-Greenstein "
                          "medium has no forward peak to truncate");
    }
    std::vector<TabulatedPhase> tables;
    std::vector<float> sigma_s;
    for (size_t i = 0; i < lambda_.size(); ++i) {
        HDR_ASSIGN_OR_RETURN(TabulatedPhase t, phase_[i].truncated(f));
        const double g_star = t.mean_cosine();
        sigma_s.push_back(
            static_cast<float>(sigma_s_[i] * (1.0 - phase_[i].mean_cosine()) / (1.0 - g_star)));
        tables.push_back(std::move(t));
    }
    return create_tabulated(lambda_, std::move(sigma_s), sigma_a_, std::move(tables));
}

double Medium::max_transport_mean_free_path() const {
    double ell = 0.0;
    for (size_t i = 0; i < lambda_.size(); ++i) {
        const double reduced = static_cast<double>(sigma_s_[i]) * (1.0 - g_[i]) + sigma_a_[i];
        ell = std::max(ell, reduced > 0.0 ? 1.0 / reduced : HUGE_VAL);
    }
    return ell;
}

void Medium::locate(float lambda_nm, int* index, float* t) const {
    detail::locate_on_grid(lambda_, lambda_nm, index, t);
}

std::string Medium::to_string() const {
    std::ostringstream os;
    os << "Medium{" << lambda_.size() << " wavelengths, " << (tabulated() ? "tabulated" : "HG")
       << " phase";
    for (size_t i = 0; i < lambda_.size(); ++i) {
        os << "; " << lambda_[i] << " nm: sigma_s " << sigma_s_[i] << " sigma_a " << sigma_a_[i]
           << " g " << g_[i];
    }
    return os.str() + "}";
}

}  // namespace hdr::render
