// SPDX-License-Identifier: MIT
// DiffuseProfile (hdr/render/bssrdf.h): the half-space Monte Carlo that tabulates R_d(r, λ) and
// W(μ, λ), its sampling, and its text form.
#include "hdr/render/bssrdf.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <numbers>
#include <sstream>

#include <tbb/parallel_for.h>

#include "hdr/core/format.h"
#include "hdr/core/rng.h"

#include "core/parallel_impl.h"
#include "grid_impl.h"
#include "path_tracer_impl.h"
#include "refraction_impl.h"

namespace hdr::render {
namespace {

using Vec3 = Eigen::Vector3f;
constexpr double kPi = std::numbers::pi;
constexpr double kFirstEdge = 1e-3;  // optical units
constexpr double kGrowth = 1.12;
constexpr size_t kMaxAnnuli = 192;  // edge(192) ≈ 3e6 optical units: never reached
constexpr int kMuBins = 16;         // uniform in μ²
constexpr double kRouletteWeight = 0.05;
constexpr int64_t kChunk = 1024;
constexpr const char* kFormat = "libhdr-diffuse-profile 1";

// The annuli's edges, edges()[k] = DiffuseProfile::edge(k).
const std::array<double, kMaxAnnuli + 1>& edges() {
    static const std::array<double, kMaxAnnuli + 1> e = [] {
        std::array<double, kMaxAnnuli + 1> a{};
        for (size_t k = 1; k <= kMaxAnnuli; ++k) {
            a[k] = kFirstEdge * std::pow(kGrowth, static_cast<double>(k - 1));
        }
        return a;
    }();
    return e;
}

size_t annulus_of(double rho) {
    if (rho < kFirstEdge) {
        return 0;
    }
    const double k = 1.0 + std::floor(std::log(rho / kFirstEdge) / std::log(kGrowth));
    return std::min(kMaxAnnuli - 1, static_cast<size_t>(k));
}

// The leaving flux of a chunk of walks at one grid wavelength.
struct Tally {
    std::vector<double> mass = std::vector<double>(kMaxAnnuli, 0.0);
    std::vector<double> mu = std::vector<double>(kMuBins, 0.0);
    double total = 0.0;
    double radius_sum = 0.0;
    double abandoned = 0.0;
    uint64_t events = 0;

    void leave(double w, double rho, float mu_out) {
        mass[annulus_of(rho)] += w;
        const int b = std::min(kMuBins - 1, static_cast<int>(mu_out * mu_out * kMuBins));
        mu[b] += w;
        total += w;
        radius_sum += w * rho;
    }
};

// Scattering directions at one grid wavelength k of the medium: its own phase function.
struct PhaseSampler {
    const Medium* medium;
    int k;

    float sample(Rng& rng) const {
        if (const PhaseTableSet* set = medium->phase_set()) {
            const float u1 = rng.uniform_float();
            const float u2 = rng.uniform_float();
            return set->sample(k, u1, u2, rng.uniform_float());
        }
        if (medium->tabulated()) {
            return medium->phase_tables()[k].sample(rng.uniform_float());
        }
        return HenyeyGreenstein{medium->g()[k]}.sample(rng.uniform_float());
    }
};

// One walk in the half-space z > 0 (optical units), lit at the origin by diffuse light.
void walk(
    const PhaseSampler& phase, double albedo, float eta, int64_t max_events, Rng& rng, Tally& t) {
    // Incidence cosine-distributed over the outside hemisphere, weight 1 − F, refracted in.
    const float mu_in = std::sqrt(1.0f - rng.uniform_float());  // in (0, 1]
    float cos_t = mu_in;
    double w = 1.0;
    if (eta != 1.0f) {
        w = 1.0 - detail::fresnel_dielectric(mu_in, eta, &cos_t);
    }
    const float phi = static_cast<float>(2.0 * kPi) * rng.uniform_float();
    const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
    Vec3 d(sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t);
    double x = 0.0, y = 0.0, z = 0.0;
    int64_t events = 0;
    for (;;) {
        const double s = -std::log(1.0 - static_cast<double>(rng.uniform_float()));
        const double zn = z + s * d.z();
        if (zn <= 0.0) {
            // Back at the surface: 1 − F leaves, the rest is reflected (TIR: F = 1).
            const double sb = -z / d.z();
            x += sb * d.x();
            y += sb * d.y();
            z = 0.0;
            const float cos_i = -d.z();
            float cos_out = cos_i;
            const float f =
                eta != 1.0f ? detail::fresnel_dielectric(cos_i, 1.0f / eta, &cos_out) : 0.0f;
            if (f < 1.0f) {
                t.leave(w * (1.0 - f), std::hypot(x, y), cos_out);
            }
            w *= f;
            if (!(w > 0.0)) {
                break;
            }
            d.z() = -d.z();
        } else {
            x += s * d.x();
            y += s * d.y();
            z = zn;
            w *= albedo;
            if (++events > max_events) {
                t.abandoned += w;
                break;
            }
            d = direction_from_cosine(d, phase.sample(rng), rng.uniform_float());
            d *= 1.5f - 0.5f * d.squaredNorm();
        }
        if (w < kRouletteWeight) {
            if (rng.uniform_double() * kRouletteWeight >= w) {
                break;
            }
            w = kRouletteWeight;
        }
    }
    t.events += static_cast<uint64_t>(std::min(events, max_events));
}

// ∫ T(μ) d(μ²) over each μ² bin (T = 1 − F, the Fresnel transmission at outside cosine μ), by
// the midpoint rule on 256 sub-intervals per bin: the normalisation of W = T V.
std::vector<double> transmission_per_bin(float eta) {
    std::vector<double> out(kMuBins, 0.0);
    constexpr int kSub = 256;
    for (int b = 0; b < kMuBins; ++b) {
        for (int i = 0; i < kSub; ++i) {
            const double m2 = (b + (i + 0.5) / kSub) / kMuBins;
            float ct;
            const double f = eta != 1.0f ? detail::fresnel_dielectric(
                                               static_cast<float>(std::sqrt(m2)), eta, &ct)
                                         : 0.0;
            out[b] += (1.0 - f) / (kSub * kMuBins);
        }
    }
    return out;
}

// The profile of a half-space under a point source falls with the distance from it; the
// tallies' annuli do not quite (Monte Carlo noise, empty annuli among full ones), and a
// probe point whose projected radius falls in an empty annulus while its distance does not
// would get an unbounded weight. So the densities mass_k / area_k are replaced by their
// least-squares non-increasing fit weighted by the areas (pool adjacent violators, e.g.
// Barlow et al. 1972, "Statistical inference under order restrictions"), which keeps every
// pooled block's flux, hence the total: ∫ R_d dA is the walks' total exactly.
void make_non_increasing(std::vector<double>* mass) {
    struct Block {
        double mass, area;
        size_t count;
    };

    std::vector<Block> blocks;
    for (size_t k = 0; k < mass->size(); ++k) {
        const double e0 = edges()[k], e1 = edges()[k + 1];
        blocks.push_back({(*mass)[k], e1 * e1 - e0 * e0, 1});
        while (blocks.size() >= 2) {
            Block& b = blocks[blocks.size() - 1];
            Block& a = blocks[blocks.size() - 2];
            if (a.mass / a.area >= b.mass / b.area) {
                break;
            }
            a = {a.mass + b.mass, a.area + b.area, a.count + b.count};
            blocks.pop_back();
        }
    }
    size_t k = 0;
    for (const Block& b : blocks) {
        for (size_t j = 0; j < b.count; ++j, ++k) {
            const double e0 = edges()[k], e1 = edges()[k + 1];
            (*mass)[k] = b.mass * (e1 * e1 - e0 * e0) / b.area;
        }
    }
}

void hash_bytes(uint64_t* h, const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
        *h = (*h ^ p[i]) * 0x100000001b3ULL;  // FNV-1a
    }
}

template <typename T>
void hash_vector(uint64_t* h, const std::vector<T>& v) {
    const uint64_t n = v.size();
    hash_bytes(h, &n, sizeof n);
    if (!v.empty()) {
        hash_bytes(h, v.data(), v.size() * sizeof(T));
    }
}

// annulus_of without a logarithm, for the renderer's lookups (several per entry point): the
// float's exponent and top 4 mantissa bits pick a bucket at most 1 + 1/16 wide (less
// than the annuli's 1.12), whose first annulus is tabulated; one comparison with the edges
// finishes it. Equal to annulus_of except where the double logarithm rounds at an edge.
size_t annulus_fast(double rho) {
    constexpr int kShift = 19;  // 23 mantissa bits − 4
    static const uint32_t kBase = std::bit_cast<uint32_t>(static_cast<float>(kFirstEdge)) >> kShift;
    static const std::vector<uint16_t> first = [] {
        const uint32_t top =
            std::bit_cast<uint32_t>(static_cast<float>(edges()[kMaxAnnuli])) >> kShift;
        std::vector<uint16_t> f(top - kBase + 1);
        for (uint32_t key = kBase; key <= top; ++key) {
            const double lo = std::bit_cast<float>(key << kShift);
            size_t j = annulus_of(lo);
            while (j > 0 && lo < edges()[j]) {
                --j;
            }
            f[key - kBase] = static_cast<uint16_t>(j);
        }
        return f;
    }();
    if (!(rho >= kFirstEdge)) {
        return 0;
    }
    const uint32_t key = std::bit_cast<uint32_t>(static_cast<float>(rho)) >> kShift;
    if (key - kBase >= first.size()) {
        return kMaxAnnuli - 1;
    }
    size_t j = first[key - kBase];
    while (j + 1 < kMaxAnnuli && rho >= edges()[j + 1]) {
        ++j;
    }
    return j;
}

}  // namespace

Result<void> ProfileParams::validate() const {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "diffuse profile", what);
    };
    if (paths < 16) {
        return bad("at least 16 walks per wavelength are needed, got " + std::to_string(paths));
    }
    if (threads < 0) {
        return bad("threads must be >= 0");
    }
    if (max_events < 1000) {
        return bad("max events must be >= 1000, got " + std::to_string(max_events));
    }
    return {};
}

double DiffuseProfile::edge(size_t k) {
    return edges()[std::min(k, kMaxAnnuli)];
}

uint64_t DiffuseProfile::fingerprint(const Medium& medium, float ior, const ProfileParams& params) {
    uint64_t h = 0xcbf29ce484222325ULL;
    hash_bytes(&h, kFormat, std::strlen(kFormat));
    hash_vector(&h, medium.lambda_nm());
    hash_vector(&h, medium.sigma_s());
    hash_vector(&h, medium.sigma_a());
    hash_vector(&h, medium.g());
    for (const TabulatedPhase& p : medium.phase_tables()) {
        hash_vector(&h, std::vector<double>(p.nodes().begin(), p.nodes().end()));
        hash_vector(&h, std::vector<double>(p.values().begin(), p.values().end()));
    }
    hash_bytes(&h, &ior, sizeof ior);
    hash_bytes(&h, &params.paths, sizeof params.paths);
    hash_bytes(&h, &params.seed, sizeof params.seed);
    hash_bytes(&h, &params.max_events, sizeof params.max_events);
    return h;
}

Result<DiffuseProfile> DiffuseProfile::compute(const Medium& medium,
                                               float ior,
                                               const ProfileParams& params,
                                               ProfileReport* report,
                                               const ProgressFn& progress) {
    HDR_RETURN_IF_ERROR(params.validate());
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "diffuse profile", what);
    };
    if (!(ior > 0.0f) || !std::isfinite(ior)) {
        return bad("the refractive index must be > 0, got " + format_number(ior));
    }
    const size_t nl = medium.size();
    for (size_t k = 0; k < nl; ++k) {
        const double st = static_cast<double>(medium.sigma_s()[k]) + medium.sigma_a()[k];
        const std::string at = " at " + format_number(medium.lambda_nm()[k]) + " nm";
        if (!(st > 0.0)) {
            return bad("the medium neither scatters nor absorbs" + at + " (sigma_t = 0)");
        }
        if (medium.sigma_a()[k] == 0.0f && ior == 1.0f) {
            return bad("albedo 1 behind an index-matched boundary" + at +
                       ": the walks' length has no finite mean");
        }
    }
    auto start = std::chrono::steady_clock::now();
    const int64_t chunks = (params.paths + kChunk - 1) / kChunk;
    const int64_t jobs = chunks * static_cast<int64_t>(nl);
    std::vector<Tally> tallies(static_cast<size_t>(jobs));
    std::atomic<int64_t> done{0};
    std::mutex progress_mutex;
    hdr::detail::run_in_arena(hdr::detail::resolve_threads(params.threads), [&] {
        tbb::parallel_for(int64_t{0}, jobs, [&](int64_t job) {
            const int k = static_cast<int>(job / chunks);
            const int64_t chunk = job % chunks;
            const double st = static_cast<double>(medium.sigma_s()[k]) + medium.sigma_a()[k];
            const double albedo = medium.sigma_s()[k] / st;
            const PhaseSampler phase{&medium, k};
            Tally& t = tallies[static_cast<size_t>(job)];
            const uint64_t stream = detail::splitmix64(params.seed ^ detail::splitmix64(k));
            for (int64_t i = chunk * kChunk; i < std::min(params.paths, (chunk + 1) * kChunk);
                 ++i) {
                Rng rng(stream, static_cast<uint64_t>(i));
                walk(phase, albedo, ior, params.max_events, rng, t);
            }
            const int64_t n = done.fetch_add(1) + 1;
            if (progress) {
                std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
                if (lock.owns_lock()) {
                    progress(static_cast<double>(n) / jobs);
                }
            }
        });
    });
    DiffuseProfile out;
    out.lambda_ = medium.lambda_nm();
    out.ior_ = ior;
    out.key_ = fingerprint(medium, ior, params);
    ProfileReport rep;
    const double n = static_cast<double>(params.paths);
    for (size_t k = 0; k < nl; ++k) {
        // Chunks summed in order: the table does not depend on the thread count.
        Tally sum;
        for (int64_t c = 0; c < chunks; ++c) {
            const Tally& t = tallies[k * chunks + c];
            for (size_t j = 0; j < kMaxAnnuli; ++j) {
                sum.mass[j] += t.mass[j];
            }
            for (int b = 0; b < kMuBins; ++b) {
                sum.mu[b] += t.mu[b];
            }
            sum.total += t.total;
            sum.radius_sum += t.radius_sum;
            sum.abandoned += t.abandoned;
            sum.events += t.events;
        }
        Table tab;
        tab.sigma_t = medium.sigma_s()[k] + medium.sigma_a()[k];
        size_t used = kMaxAnnuli;
        while (used > 0 && sum.mass[used - 1] == 0.0) {
            --used;
        }
        tab.mass.assign(sum.mass.begin(), sum.mass.begin() + used);
        for (double& m : tab.mass) {
            m /= n;
        }
        make_non_increasing(&tab.mass);
        // V_b = (flux fraction in bin b) / (π ∫_b T d(μ²)), so that W = T V integrates to 1.
        const std::vector<double> tb = transmission_per_bin(ior);
        double tsum = 0.0;
        for (double x : tb) {
            tsum += x;
        }
        tab.weight_mu.assign(kMuBins, 1.0 / (kPi * tsum));
        if (sum.total > 0.0) {
            for (int b = 0; b < kMuBins; ++b) {
                tab.weight_mu[b] = tb[b] > 0.0 ? sum.mu[b] / sum.total / (kPi * tb[b]) : 0.0;
            }
            tab.mean_radius = sum.radius_sum / sum.total;
        }
        rep.events += sum.events;
        rep.abandoned_weight = std::max(rep.abandoned_weight, sum.abandoned / n);
        out.tables_.push_back(std::move(tab));
    }
    out.finish();
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (report != nullptr) {
        *report = rep;
    }
    return out;
}

void DiffuseProfile::finish() {
    reach_ = 0.0f;
    probe_radius_ = 0.0f;
    for (Table& t : tables_) {
        t.rho = 0.0;
        t.cdf.resize(t.mass.size());
        for (size_t j = 0; j < t.mass.size(); ++j) {
            t.rho += t.mass[j];
            t.cdf[j] = t.rho;
        }
        for (double& c : t.cdf) {
            c /= t.rho > 0.0 ? t.rho : 1.0;
        }
        // Both in double, then stored as floats for the lookups (from_text refuses a table
        // whose values a float cannot hold: profile_fuzz found a pdf of inf and of NaN when
        // the pdf was the float density times a float 1/ρ_d).
        t.density.resize(t.mass.size());
        t.pdf_density.resize(t.mass.size());
        for (size_t j = 0; j < t.mass.size(); ++j) {
            const double d = annulus_density(t, j);
            t.density[j] = static_cast<float>(d);
            t.pdf_density[j] = t.rho > 0.0 ? static_cast<float>(d / t.rho) : 0.0f;
        }
        reach_ = std::max(reach_, static_cast<float>(edge(t.mass.size()) / t.sigma_t));
        const size_t q = static_cast<size_t>(
            std::lower_bound(t.cdf.begin(), t.cdf.end(), kProbeQuantile) - t.cdf.begin());
        probe_radius_ = std::max(
            probe_radius_, static_cast<float>(edge(std::min(q + 1, t.mass.size())) / t.sigma_t));
    }
}

void DiffuseProfile::locate(float lambda_nm, int* k, float* t) const {
    detail::locate_on_grid(lambda_, lambda_nm, k, t);
}

float DiffuseProfile::table_profile(const Table& t, float r_mm) {
    const size_t j = annulus_fast(static_cast<double>(t.sigma_t) * r_mm);
    return j < t.density.size() ? t.density[j] : 0.0f;
}

float DiffuseProfile::table_pdf(const Table& t, float r_mm) {
    const size_t j = annulus_fast(static_cast<double>(t.sigma_t) * r_mm);
    return j < t.pdf_density.size() ? t.pdf_density[j] : 0.0f;
}

double DiffuseProfile::annulus_density(const Table& t, size_t j) {
    const double e0 = edge(j), e1 = edge(j + 1);
    return static_cast<double>(t.sigma_t) * t.sigma_t * t.mass[j] / (kPi * (e1 * e1 - e0 * e0));
}

float DiffuseProfile::profile(float r_mm, float lambda_nm) const {
    return profile(r_mm, locate(lambda_nm));
}

float DiffuseProfile::profile(float r_mm, Location at) const {
    float p = table_profile(tables_[at.k], r_mm);
    if (at.t > 0.0f) {
        p += at.t * (table_profile(tables_[at.k + 1], r_mm) - p);
    }
    return p;
}

float DiffuseProfile::pdf(float r_mm, float lambda_nm) const {
    return pdf(r_mm, locate(lambda_nm));
}

float DiffuseProfile::pdf(float r_mm, Location at) const {
    float p = table_pdf(tables_[at.k], r_mm);
    if (at.t > 0.0f) {
        p += at.t * (table_pdf(tables_[at.k + 1], r_mm) - p);
    }
    return p;
}

float DiffuseProfile::sample_radius(float lambda_nm, float u1, float u2, float u3) const {
    int k;
    float t;
    locate(lambda_nm, &k, &t);
    const Table& tab = tables_[u1 < t ? k + 1 : k];
    if (tab.cdf.empty()) {
        return 0.0f;
    }
    const size_t j =
        std::min<size_t>(tab.cdf.size() - 1,
                         static_cast<size_t>(std::upper_bound(tab.cdf.begin(), tab.cdf.end(), u2) -
                                             tab.cdf.begin()));
    const double e0 = edge(j), e1 = edge(j + 1);
    const double rho = std::sqrt(e0 * e0 + u3 * (e1 * e1 - e0 * e0));
    return static_cast<float>(rho / tab.sigma_t);
}

float DiffuseProfile::total_reflectance(float lambda_nm) const {
    int k;
    float t;
    locate(lambda_nm, &k, &t);
    double r = tables_[k].rho;
    if (t > 0.0f) {
        r += t * (tables_[k + 1].rho - r);
    }
    return static_cast<float>(r);
}

float DiffuseProfile::mean_free_path(float lambda_nm) const {
    int k;
    float t;
    locate(lambda_nm, &k, &t);
    float st = tables_[k].sigma_t;
    if (t > 0.0f) {
        st += t * (tables_[k + 1].sigma_t - st);
    }
    return 1.0f / st;
}

float DiffuseProfile::mean_exit_radius(float lambda_nm) const {
    int k;
    float t;
    locate(lambda_nm, &k, &t);
    auto moment = [&](const Table& tab) { return tab.rho * tab.mean_radius / tab.sigma_t; };
    double num = (1.0 - t) * moment(tables_[k]);
    double den = (1.0 - t) * tables_[k].rho;
    if (t > 0.0f) {
        num += t * moment(tables_[k + 1]);
        den += t * tables_[k + 1].rho;
    }
    return den > 0.0 ? static_cast<float>(num / den) : 0.0f;
}

float DiffuseProfile::max_radius(float lambda_nm) const {
    int k;
    float t;
    locate(lambda_nm, &k, &t);
    auto reach = [&](const Table& tab) {
        return static_cast<float>(edge(tab.mass.size()) / tab.sigma_t);
    };
    return t > 0.0f ? std::max(reach(tables_[k]), reach(tables_[k + 1])) : reach(tables_[k]);
}

float DiffuseProfile::exit_weight(float mu, float lambda_nm) const {
    const float m = std::clamp(mu, 0.0f, 1.0f);
    float ct;
    const float f = ior_ != 1.0f ? detail::fresnel_dielectric(m, ior_, &ct) : 0.0f;
    return (1.0f - f) * exit_ratio(m, lambda_nm);
}

float DiffuseProfile::exit_ratio(float mu, float lambda_nm) const {
    return exit_ratio(mu, locate(lambda_nm));
}

float DiffuseProfile::exit_ratio(float mu, Location at) const {
    const float m = std::clamp(mu, 0.0f, 1.0f);
    const int b = std::min(kMuBins - 1, static_cast<int>(m * m * kMuBins));
    double w = tables_[at.k].weight_mu[b];
    if (at.t > 0.0f) {
        w += at.t * (tables_[at.k + 1].weight_mu[b] - w);
    }
    return static_cast<float>(w);
}

std::string DiffuseProfile::to_text() const {
    std::string s = std::string(kFormat) + "\n";
    char buf[64];
    std::snprintf(buf, sizeof buf, "key %016" PRIx64 "\n", key_);
    s += buf;
    std::snprintf(buf, sizeof buf, "ior %.9g\nwavelengths %zu\n", ior_, lambda_.size());
    s += buf;
    auto list = [&](const char* name, const std::vector<double>& v) {
        s += name;
        for (double x : v) {
            std::snprintf(buf, sizeof buf, " %.17g", x);
            s += buf;
        }
        s += "\n";
    };
    for (size_t k = 0; k < lambda_.size(); ++k) {
        const Table& t = tables_[k];
        std::snprintf(buf,
                      sizeof buf,
                      "lambda %.9g sigma_t %.9g ",
                      static_cast<double>(lambda_[k]),
                      static_cast<double>(t.sigma_t));
        s += buf;
        std::snprintf(buf, sizeof buf, "mean_radius %.17g\n", t.mean_radius);
        s += buf;
        list("mass", t.mass);
        list("mu", t.weight_mu);
    }
    return s;
}

Result<DiffuseProfile> DiffuseProfile::from_text(std::string_view text,
                                                 const std::string& name,
                                                 uint64_t expected_key) {
    std::istringstream in{std::string(text)};
    std::string line;
    int line_no = 0;
    auto fail = [&](const std::string& what) {
        return make_error(
            ErrorCode::kInvalidData, name, "line " + std::to_string(line_no) + ": " + what);
    };
    auto next = [&](std::istringstream* ls, const std::string& word) {
        if (!std::getline(in, line)) {
            return false;
        }
        ++line_no;
        ls->clear();
        ls->str(line);
        std::string w;
        return static_cast<bool>(*ls >> w) && w == word;
    };
    std::istringstream ls;
    if (!std::getline(in, line) || line != kFormat) {
        line_no = 1;
        return fail(std::string("not a diffuse profile table (expected '") + kFormat + "')");
    }
    line_no = 1;
    DiffuseProfile out;
    std::string hex;
    if (!next(&ls, "key") || !(ls >> hex)) {
        return fail("expected 'key HEX'");
    }
    out.key_ = std::strtoull(hex.c_str(), nullptr, 16);
    if (expected_key != 0 && out.key_ != expected_key) {
        return fail("the table is of another medium or simulation (key " + hex + ")");
    }
    size_t n = 0;
    if (!next(&ls, "ior") || !(ls >> out.ior_) || !(out.ior_ > 0.0f)) {
        return fail("expected 'ior X' with X > 0");
    }
    if (!next(&ls, "wavelengths") || !(ls >> n) || n == 0 || n > 100000) {
        return fail("expected 'wavelengths N' with N >= 1");
    }
    for (size_t k = 0; k < n; ++k) {
        Table t;
        float lambda = 0.0f;
        std::string w1, w2;
        if (!next(&ls, "lambda") || !(ls >> lambda >> w1 >> t.sigma_t >> w2 >> t.mean_radius) ||
            w1 != "sigma_t" || w2 != "mean_radius" || !(t.sigma_t > 0.0f) ||
            !std::isfinite(t.sigma_t) || !(t.mean_radius >= 0.0) ||
            !std::isfinite(static_cast<float>(t.mean_radius)) ||
            (k > 0 && !(lambda > out.lambda_.back()))) {
            return fail("expected 'lambda L sigma_t S mean_radius M' (increasing L, S > 0)");
        }
        double v;
        if (!next(&ls, "mass")) {
            return fail("expected 'mass ...'");
        }
        while (ls >> v) {
            if (!(v >= 0.0) || t.mass.size() >= kMaxAnnuli) {
                return fail("bad annulus flux");
            }
            t.mass.push_back(v);
        }
        if (!next(&ls, "mu")) {
            return fail("expected 'mu ...'");
        }
        while (ls >> v) {
            // Finite as a float too: the queries answer in float (profile_fuzz found a
            // 1.7e139 weight that read as a double and answered inf).
            if (!(v >= 0.0) || !std::isfinite(static_cast<float>(v))) {
                return fail("bad exit weight");
            }
            t.weight_mu.push_back(v);
        }
        if (t.weight_mu.size() != kMuBins) {
            return fail("expected " + std::to_string(kMuBins) + " exit weights");
        }
        double rho = 0.0;
        for (double m : t.mass) {
            rho += m;
        }
        if (!(rho <= 1.0 + 1e-9)) {
            return fail("total reflectance above 1");
        }
        // The lookups answer R_d and its pdf R_d / ρ_d in float: a table whose values a float
        // cannot hold (a σ_t of 1e18 mm⁻¹, a ρ_d of 1e-180) is no table a simulation makes.
        t.rho = rho;
        for (size_t j = 0; j < t.mass.size(); ++j) {
            const double d = annulus_density(t, j);
            if (!std::isfinite(static_cast<float>(d)) ||
                (rho > 0.0 && !std::isfinite(static_cast<float>(d / rho)))) {
                return fail(
                    "R_d or its pdf beyond a float's range (sigma_t too large or total "
                    "reflectance too small)");
            }
        }
        out.lambda_.push_back(lambda);
        out.tables_.push_back(std::move(t));
    }
    out.finish();
    return out;
}

std::string DiffuseProfile::to_string() const {
    std::ostringstream os;
    os << "DiffuseProfile{" << lambda_.size() << " wavelengths, ior " << ior_;
    for (size_t k = 0; k < lambda_.size(); k += std::max<size_t>(1, lambda_.size() / 4)) {
        os << "; " << lambda_[k] << " nm: rho_d " << total_reflectance(lambda_[k])
           << ", mean exit radius " << mean_exit_radius(lambda_[k]) << " mm";
    }
    os << "}";
    return os.str();
}

}  // namespace hdr::render
