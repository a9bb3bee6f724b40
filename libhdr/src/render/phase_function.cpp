// SPDX-License-Identifier: MIT
#include "hdr/render/phase_function.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hdr::render {
namespace {

constexpr float kInv4Pi = 0.25f * std::numbers::inv_pi_v<float>;
constexpr int kGuideSize = 256;

}  // namespace

float HenyeyGreenstein::eval(float mu) const {
    float d = 1.0f + g * g - 2.0f * g * mu;
    return kInv4Pi * (1.0f - g * g) / (d * std::sqrt(d));
}

float HenyeyGreenstein::sample(float u) const {
    if (std::abs(g) < 1e-3f) {
        return 1.0f - 2.0f * u;
    }
    float s = (1.0f - g * g) / (1.0f - g + 2.0f * g * u);
    float mu = (1.0f + g * g - s * s) / (2.0f * g);
    return std::clamp(mu, -1.0f, 1.0f);
}

Result<TabulatedPhase> TabulatedPhase::from_cosines(std::span<const double> mu,
                                                    std::span<const double> p) {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "tabulated phase function", what);
    };
    if (mu.size() != p.size() || mu.size() < 2) {
        return bad("need >= 2 nodes and as many values as nodes");
    }
    if (std::abs(mu.front() + 1.0) > 1e-6 || std::abs(mu.back() - 1.0) > 1e-6) {
        return bad("the cos(theta) grid must span [-1, 1]");
    }
    double integral = 0.0;
    for (size_t i = 0; i < mu.size(); ++i) {
        if (!std::isfinite(p[i]) || p[i] < 0.0) {
            return bad("value " + std::to_string(i) + " is negative or not finite");
        }
        if (i > 0) {
            if (!(mu[i] > mu[i - 1])) {
                return bad("the cos(theta) grid must be strictly increasing");
            }
            integral += 0.5 * (p[i] + p[i - 1]) * (mu[i] - mu[i - 1]);
        }
    }
    integral *= 2.0 * std::numbers::pi;
    if (!(integral > 0.0)) {
        return bad("all values are zero");
    }
    TabulatedPhase t;
    size_t n = mu.size();
    t.mu_.resize(n);
    t.p_.resize(n);
    t.cdf_.resize(n);
    double acc = 0.0;
    for (size_t i = 0; i < n; ++i) {
        t.mu_[i] = i == 0 ? -1.0 : (i + 1 == n ? 1.0 : mu[i]);
        t.p_[i] = p[i] / integral;
        if (i > 0) {
            acc += std::numbers::pi * (p[i] + p[i - 1]) * (mu[i] - mu[i - 1]) / integral;
        }
        t.cdf_[i] = acc;
    }
    t.cdf_.back() = 1.0;
    // Guide table (Chen & Wu's cutpoint method): a bin index to start the search from.
    t.guide_.resize(kGuideSize + 1);
    size_t bin = 0;
    for (int k = 0; k <= kGuideSize; ++k) {
        double target = static_cast<double>(k) / kGuideSize;
        while (bin + 2 < n && t.cdf_[bin + 1] <= target) {
            ++bin;
        }
        t.guide_[k] = static_cast<int>(bin);
    }
    // μ guide for eval(): bucket k covers [−1 + 2k/K, −1 + 2(k+1)/K); eval binary-searches
    // only between the bins of its bucket's ends.
    t.mu_guide_.resize(kGuideSize * 4 + 2);
    bin = 0;
    for (size_t k = 0; k < t.mu_guide_.size(); ++k) {
        double m = -1.0 + 2.0 * static_cast<double>(k) / (kGuideSize * 4);
        while (bin + 2 < n && t.mu_[bin + 1] <= m) {
            ++bin;
        }
        t.mu_guide_[k] = static_cast<int>(bin);
    }
    return t;
}

Result<TabulatedPhase> TabulatedPhase::from_angles(std::span<const double> theta_rad,
                                                   std::span<const double> p) {
    if (theta_rad.size() != p.size() || theta_rad.size() < 2) {
        return make_error(ErrorCode::kInvalidArgument,
                          "tabulated phase function",
                          "need >= 2 nodes and as many values as nodes");
    }
    size_t n = theta_rad.size();
    std::vector<double> mu(n);
    std::vector<double> pv(n);
    for (size_t i = 0; i < n; ++i) {
        if (i > 0 && !(theta_rad[i] > theta_rad[i - 1])) {
            return make_error(ErrorCode::kInvalidArgument,
                              "tabulated phase function",
                              "the theta grid must be strictly increasing");
        }
        mu[n - 1 - i] = std::cos(theta_rad[i]);
        pv[n - 1 - i] = p[i];
    }
    if (std::abs(theta_rad.front()) > 1e-6 ||
        std::abs(theta_rad.back() - std::numbers::pi) > 1e-6) {
        return make_error(ErrorCode::kInvalidArgument,
                          "tabulated phase function",
                          "the theta grid must span [0, pi]");
    }
    mu.front() = -1.0;
    mu.back() = 1.0;
    return from_cosines(mu, pv);
}

Result<TabulatedPhase> TabulatedPhase::from_mie(const mie::PhaseTable& table) {
    std::vector<double> theta(table.theta().begin(), table.theta().end());
    std::vector<double> p(table.values().begin(), table.values().end());
    return from_angles(theta, p);
}

float TabulatedPhase::eval(float mu_f) const {
    double mu = std::clamp(static_cast<double>(mu_f), -1.0, 1.0);
    int k = std::min(static_cast<int>((mu + 1.0) * 0.5 * (kGuideSize * 4)), kGuideSize * 4);
    auto lo = mu_.begin() + mu_guide_[k];
    auto hi = mu_.begin() + std::min<size_t>(mu_guide_[k + 1] + 2, mu_.size());
    auto it = std::upper_bound(lo, hi, mu);
    size_t i = std::min<size_t>(std::max<ptrdiff_t>(it - mu_.begin(), 1), mu_.size() - 1) - 1;
    double t = (mu - mu_[i]) / (mu_[i + 1] - mu_[i]);
    return static_cast<float>(p_[i] + t * (p_[i + 1] - p_[i]));
}

float TabulatedPhase::sample(float u_f) const {
    double u = u_f;
    int k = std::min(static_cast<int>(u * kGuideSize), kGuideSize);
    size_t i = static_cast<size_t>(guide_[k]);
    while (i + 2 < cdf_.size() && cdf_[i + 1] <= u) {
        ++i;
    }
    // Within bin i the density in μ is 2π (p0 + (p1 − p0) s / h) for s in [0, h]; solve
    // 2π (p0 s + (p1 − p0) s² / (2h)) = u − cdf_[i] for s (the cancellation-free root).
    double h = mu_[i + 1] - mu_[i];
    double p0 = p_[i];
    double p1 = p_[i + 1];
    double target = std::max(u - cdf_[i], 0.0) / (2.0 * std::numbers::pi);
    double a = 0.5 * (p1 - p0) / h;
    double s;
    if (std::abs(a) * h < 1e-9 * std::max(p0, 1e-300)) {
        s = p0 > 0.0 ? target / p0 : 0.5 * h;
    } else {
        double disc = std::max(p0 * p0 + 4.0 * a * target, 0.0);
        s = 2.0 * target / (p0 + std::sqrt(disc));
    }
    return static_cast<float>(std::clamp(mu_[i] + std::clamp(s, 0.0, h), -1.0, 1.0));
}

double TabulatedPhase::mean_cosine() const {
    // 2π ∫ μ p(μ) dμ over each linear piece, exactly.
    double m = 0.0;
    for (size_t i = 0; i + 1 < mu_.size(); ++i) {
        double a = mu_[i], b = mu_[i + 1];
        double pa = p_[i], pb = p_[i + 1];
        double slope = (pb - pa) / (b - a);
        double c0 = pa - slope * a;  // p = c0 + slope μ
        m += c0 * (b * b - a * a) / 2.0 + slope * (b * b * b - a * a * a) / 3.0;
    }
    return 2.0 * std::numbers::pi * m;
}

Result<TabulatedPhase> TabulatedPhase::truncated(double f) const {
    if (!(f >= 0.0 && f <= 0.99)) {
        return make_error(ErrorCode::kInvalidArgument,
                          "delta-M",
                          "truncated fraction f must lie in [0, 0.99], got " + std::to_string(f));
    }
    // Mass of the model clipped at level c, 2π Σ trapezoids of min(p, c): increasing in c.
    auto mass = [&](double c) {
        double m = 0.0;
        for (size_t i = 0; i + 1 < mu_.size(); ++i) {
            m += (std::min(p_[i], c) + std::min(p_[i + 1], c)) * (mu_[i + 1] - mu_[i]);
        }
        return std::numbers::pi * m;
    };
    double lo = 0.0, hi = *std::max_element(p_.begin(), p_.end());
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double c = 0.5 * (lo + hi);
        (mass(c) > 1.0 - f ? hi : lo) = c;
    }
    std::vector<double> clipped(p_.size());
    for (size_t i = 0; i < p_.size(); ++i) {
        clipped[i] = std::min(p_[i], hi);
    }
    return from_cosines(mu_, clipped);
}

Result<PhaseTableSet> PhaseTableSet::create(std::span<const TabulatedPhase> tables) {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "phase table set", what);
    };
    if (tables.empty()) {
        return bad("no tables");
    }
    PhaseTableSet s;
    s.tables_ = tables.size();
    s.mu_.assign(tables[0].nodes().begin(), tables[0].nodes().end());
    const size_t n = s.mu_.size();
    for (size_t k = 1; k < tables.size(); ++k) {
        auto m = tables[k].nodes();
        if (m.size() != n || !std::equal(m.begin(), m.end(), s.mu_.begin())) {
            return bad("table " + std::to_string(k) + " has other mu nodes than table 0");
        }
    }
    const size_t t = s.tables_;
    s.p_.resize(n * t);
    for (size_t k = 0; k < t; ++k) {
        auto v = tables[k].values();
        for (size_t i = 0; i < n; ++i) {
            s.p_[i * t + k] = static_cast<float>(v[i]);
        }
    }
    // Guide over q = 1 − ((1 − μ)/2)^{1/4}: bucket b starts one interval before the one
    // holding μ(q = b / K) (the margin absorbs float rounding of q in locate()).
    const size_t intervals = n - 1;
    const int buckets = static_cast<int>(std::max<size_t>(256, 4 * intervals));
    s.guide_.resize(buckets + 1);
    size_t j = 0;
    for (int b = 0; b <= buckets; ++b) {
        double q = static_cast<double>(b) / buckets;
        double w = 1.0 - q;
        double mu = 1.0 - 2.0 * w * w * w * w;
        while (j + 1 < intervals && s.mu_[j + 1] <= mu) {
            ++j;
        }
        s.guide_[b] = static_cast<int>(j > 0 ? j - 1 : 0);
    }
    // Alias tables (Vose 1991): interval masses ∝ the trapezoids of the float values.
    s.alias_.resize(t * intervals);
    std::vector<double> mass(intervals);
    std::vector<int> small, large;
    for (size_t k = 0; k < t; ++k) {
        double total = 0.0;
        for (size_t i = 0; i < intervals; ++i) {
            mass[i] = 0.5 * (static_cast<double>(s.p_[i * t + k]) + s.p_[(i + 1) * t + k]) *
                      (s.mu_[i + 1] - s.mu_[i]);
            total += mass[i];
        }
        if (!(total > 0.0)) {
            return bad("table " + std::to_string(k) + " is zero");
        }
        small.clear();
        large.clear();
        for (size_t i = 0; i < intervals; ++i) {
            mass[i] *= static_cast<double>(intervals) / total;
            (mass[i] < 1.0 ? small : large).push_back(static_cast<int>(i));
        }
        AliasSlot* slots = &s.alias_[k * intervals];
        while (!small.empty() && !large.empty()) {
            int l = small.back();
            small.pop_back();
            int g = large.back();
            slots[l] = {static_cast<float>(mass[l]), g};
            mass[g] = (mass[g] + mass[l]) - 1.0;
            if (mass[g] < 1.0) {
                large.pop_back();
                small.push_back(g);
            }
        }
        for (int i : large) {
            slots[i] = {1.0f, i};
        }
        for (int i : small) {  // only rounding leftovers, mass ≈ 1
            slots[i] = {1.0f, i};
        }
    }
    return s;
}

PhaseTableSet::Location PhaseTableSet::locate(float mu_f) const {
    const double mu = std::clamp(static_cast<double>(mu_f), -1.0, 1.0);
    const int last = static_cast<int>(mu_.size()) - 2;  // last interval
    const int buckets = static_cast<int>(guide_.size()) - 1;
    float w = std::sqrt(std::sqrt(0.5f * (1.0f - static_cast<float>(mu))));
    int b = std::clamp(static_cast<int>((1.0f - w) * buckets), 0, buckets - 1);
    int i = guide_[b];
    const int hi = std::min(guide_[b + 1] + 2, last);
    while (i < hi && mu_[i + 1] <= mu) {
        ++i;
    }
    if (!(mu_[i] <= mu && (mu <= mu_[i + 1] || i == last))) {
        // Not reached for valid grids (the guide's margin covers q's rounding); kept so that
        // a pathological grid still gets the exact interval.
        auto it = std::upper_bound(mu_.begin(), mu_.end(), mu);
        i = std::clamp(static_cast<int>(it - mu_.begin()) - 1, 0, last);
    }
    Location loc;
    loc.i = i;
    loc.f = static_cast<float>(std::clamp((mu - mu_[i]) / (mu_[i + 1] - mu_[i]), 0.0, 1.0));
    return loc;
}

float PhaseTableSet::sample(int table, float u1, float u2, float u3, Location* loc) const {
    const size_t intervals = mu_.size() - 1;
    size_t j = std::min(static_cast<size_t>(u1 * static_cast<float>(intervals)), intervals - 1);
    const AliasSlot& slot = alias_[static_cast<size_t>(table) * intervals + j];
    if (u2 >= slot.keep) {
        j = static_cast<size_t>(slot.other);
    }
    // Inside interval j the density is linear, p0 → p1 over h; invert its CDF (the
    // cancellation-free root of p0 s + (p1 − p0) s² / (2h) = u3 (p0 + p1) h / 2).
    const double h = mu_[j + 1] - mu_[j];
    const double p0 = p_[j * tables_ + table];
    const double p1 = p_[(j + 1) * tables_ + table];
    const double target = static_cast<double>(u3) * 0.5 * (p0 + p1) * h;
    const double a = 0.5 * (p1 - p0) / h;
    const double den = p0 + std::sqrt(std::max(p0 * p0 + 4.0 * a * target, 0.0));
    const double s = den > 0.0 ? 2.0 * target / den : static_cast<double>(u3) * h;
    const double sc = std::clamp(s, 0.0, h);
    if (loc != nullptr) {
        loc->i = static_cast<int>(j);
        loc->f = static_cast<float>(sc / h);
    }
    return static_cast<float>(std::clamp(mu_[j] + sc, -1.0, 1.0));
}

void orthonormal_basis(const Eigen::Vector3f& n, Eigen::Vector3f* t, Eigen::Vector3f* b) {
    float sign = std::copysign(1.0f, n.z());
    float a = -1.0f / (sign + n.z());
    float bb = n.x() * n.y() * a;
    *t = Eigen::Vector3f(1.0f + sign * n.x() * n.x() * a, sign * bb, -sign * n.x());
    *b = Eigen::Vector3f(bb, sign + n.y() * n.y() * a, -n.y());
}

Eigen::Vector3f direction_from_cosine(const Eigen::Vector3f& dir, float mu, float u) {
    Eigen::Vector3f t, b;
    orthonormal_basis(dir, &t, &b);
    float sin_theta = std::sqrt(std::max(0.0f, 1.0f - mu * mu));
    float phi = 2.0f * std::numbers::pi_v<float> * u;
    return (sin_theta * std::cos(phi)) * t + (sin_theta * std::sin(phi)) * b + mu * dir;
}

}  // namespace hdr::render
