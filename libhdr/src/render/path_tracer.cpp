// SPDX-License-Identifier: MIT
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include "hdr/render/light_probe.h"
#include "hdr/render/medium.h"

#include "guiding_impl.h"
#include "path_tracer_impl.h"
#include "refraction_impl.h"
#include "zoned_impl.h"

namespace hdr::render {
namespace {

using Context = detail::TraceContext;
using detail::fresnel_dielectric;
using Vec3 = Eigen::Vector3f;
constexpr int kN = kPathWavelengths;
constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kInf = std::numeric_limits<float>::infinity();

// The medium at one path's wavelengths: coefficients interpolated in λ, and per wavelength
// either an HG asymmetry or a two-table mixture (lower table index, weight of the upper).
struct PathMedium {
    SampledSpectrum sigma_t;
    SampledSpectrum sigma_s;
    SampledSpectrum g;
    std::array<int, kN> table{};
    SampledSpectrum mix;
    const Medium* medium = nullptr;
    const PhaseTableSet* set = nullptr;
    bool grey_phase = true;
    // For the free-flight update without divisions: σ_s / σ_t,0, σ_t / σ_t,0, σ_t − σ_t,0
    // (then σ_s,i T_i / (σ_t,0 T_0) = (σ_s,i / σ_t,0) e^{−(σ_t,i − σ_t,0) t}).
    float inv_sigma_t0 = 0.0f;
    SampledSpectrum ss_ratio = SampledSpectrum::Zero(), st_ratio = SampledSpectrum::Zero(),
                    dsig = SampledSpectrum::Zero();

    PathMedium(const Medium& m, const SampledSpectrum& lambdas) : medium(&m), set(m.phase_set()) {
        for (int i = 0; i < kN; ++i) {
            int k;
            float t;
            m.locate(lambdas[i], &k, &t);
            int k1 = std::min<int>(k + 1, static_cast<int>(m.size()) - 1);
            float ss = m.sigma_s()[k] + t * (m.sigma_s()[k1] - m.sigma_s()[k]);
            float sa = m.sigma_a()[k] + t * (m.sigma_a()[k1] - m.sigma_a()[k]);
            sigma_s[i] = ss;
            sigma_t[i] = ss + sa;
            g[i] = m.g()[k] + t * (m.g()[k1] - m.g()[k]);
            table[i] = k;
            mix[i] = k1 == k ? 0.0f : t;
        }
        if (sigma_t[0] > 0.0f) {
            inv_sigma_t0 = 1.0f / sigma_t[0];
            ss_ratio = sigma_s * inv_sigma_t0;
            st_ratio = sigma_t * inv_sigma_t0;
            dsig = sigma_t - sigma_t[0];
        }
        for (int i = 1; i < kN; ++i) {
            grey_phase = grey_phase &&
                         (m.tabulated() ? table[i] == table[0] && mix[i] == mix[0] : g[i] == g[0]);
        }
    }

    float eval_table(int i, float mu) const {
        const auto& tabs = medium->phase_tables();
        float p = tabs[table[i]].eval(mu);
        if (mix[i] > 0.0f) {
            p += mix[i] * (tabs[table[i] + 1].eval(mu) - p);
        }
        return p;
    }

    SampledSpectrum eval_all(float mu) const {
        if (!medium->tabulated()) {
            SampledSpectrum d = 1.0f + g * g - 2.0f * g * mu;
            return (0.25f / kPi) * (1.0f - g * g) / (d * d.sqrt());
        }
        SampledSpectrum p;
        if (set != nullptr) {
            // One interval lookup for all the path's wavelengths (shared μ grid).
            return eval_set(set->locate(mu));
        }
        p[0] = eval_table(0, mu);
        for (int i = 1; i < kN; ++i) {
            p[i] = grey_phase ? p[0] : eval_table(i, mu);
        }
        return p;
    }

    float eval_set_hero(const PhaseTableSet::Location& loc) const {
        float a = set->eval(table[0], loc);
        return mix[0] > 0.0f ? a + mix[0] * (set->eval(table[0] + 1, loc) - a) : a;
    }

    // All wavelengths' phase values at a located μ (PhaseTableSet media).
    SampledSpectrum eval_set(const PhaseTableSet::Location& loc) const {
        auto at = [&](int i) {
            float a = set->eval(table[i], loc);
            return mix[i] > 0.0f ? a + mix[i] * (set->eval(table[i] + 1, loc) - a) : a;
        };
        if (grey_phase) {
            return SampledSpectrum::Constant(at(0));
        }
        SampledSpectrum p;
        for (int i = 0; i < kN; ++i) {
            p[i] = at(i);
        }
        return p;
    }

    // μ for the hero wavelength: pick one of its two neighbouring grid tables with its
    // mixture weight, then sample that table.
    // `ph` receives the phase values of all wavelengths at the sampled μ.
    // `hero_only`: only ph[0] is needed (the others are set to it).
    float sample_hero(Rng& rng, SampledSpectrum* ph, bool hero_only = false) const {
        if (!medium->tabulated()) {
            float mu = HenyeyGreenstein{g[0]}.sample(rng.uniform_float());
            *ph = eval_all(mu);
            return mu;
        }
        int k = rng.uniform_float() < mix[0] ? table[0] + 1 : table[0];
        if (set != nullptr) {
            float u1 = rng.uniform_float();
            float u2 = rng.uniform_float();
            PhaseTableSet::Location loc;
            float mu = set->sample(k, u1, u2, rng.uniform_float(), &loc);
            *ph = hero_only ? SampledSpectrum::Constant(eval_set_hero(loc)) : eval_set(loc);
            return mu;
        }
        float mu = medium->phase_tables()[k].sample(rng.uniform_float());
        *ph = eval_all(mu);
        return mu;
    }
};

// The BSSRDF probes' probability of each tangent axis (the normal axis takes the rest).
constexpr float kTangentAxisProb = 0.1f;

// Roulette at a BSSRDF entry point survives with min(1, 4 max_i w_i): the path from there is a
// few events long, and killing a weight near 1 with probability 1 − w (the default rule) would
// add variance to the half of the irradiance estimate its continuation carries.
constexpr float kBssrdfRouletteScale = 4.0f;

// Refractive NEE connects only from vertices within this many mean free paths (at the path's
// least extinguished wavelength) of the boundary: the transmittance beyond is < e^-8 (3e-4).
constexpr float kRefractiveNeeDepth = 8.0f;

// A guard against a path that never leaves the clear glass (boundary events are not counted
// by max_depth): no state reached from outside or from the medium is trapped (a ray that
// entered the wall can leave by the face it came through; its invariants, |d_y| and the skew,
// are kept by every reflection), so the guard is not expected to act (a path ended here
// simply stops; nothing counts it).
constexpr int kMaxWallCrossings = 1 << 16;

class PathTracer {
public:
    PathTracer(const Context& ctx, const SampledSpectrum& lambdas)
        : c_(ctx), pm_(*ctx.medium, lambdas), basis_(lambdas), lambdas_(lambdas) {
        if (ctx.deep_medium) {
            pm_deep_.emplace(*ctx.deep_medium, lambdas);
        }
        if (ctx.scene->floor) {
            const auto& a = ctx.scene->floor->albedo;
            floor_albedo_ = basis_(a[0], a[1], a[2]).max(0.0f);
        }
        {
            const float sa = pm_.sigma_t[0] - pm_.sigma_s[0];
            sigma_tr0_ =
                std::sqrt(std::max(0.0f, 3.0f * sa * (pm_.sigma_s[0] * (1.0f - pm_.g[0]) + sa)));
        }
        if (ctx.guide_probability > 0.0f && !ctx.deep_medium) {
            init_guiding();
        }
        float sigma_min = pm_.sigma_t.minCoeff();
        nee_delta_max_ = sigma_min > 0.0f ? kRefractiveNeeDepth / sigma_min : kInf;
        inside_scale_ = ctx.scene->body.ior * ctx.scene->body.ior;
        refractive_nee_ =
            ctx.refractive_nee && !ctx.matched && ctx.scene->body.shape.kind != ShapeKind::kSphere;
        wall_ = ctx.scene->body.wall.has_value();
        if (wall_) {
            hull_ = ctx.scene->body.wall_hull();
        }
        if (ctx.bssrdf != nullptr) {
            max_radius_ = ctx.bssrdf->probe_radius();
            for (int i = 0; i < kN; ++i) {
                ploc_[i] = ctx.bssrdf->locate(lambdas[i]);
            }
        }
    }

    SampledSpectrum env_radiance(const std::array<float, 3>& rgb) const {
        if (c_.flat_spectrum) {
            return SampledSpectrum::Constant(c_.env_scale *
                                             luminance_rec709(rgb[0], rgb[1], rgb[2]));
        }
        return c_.env_scale * basis_(rgb[0], rgb[1], rgb[2]);
    }

    // Distance along (o, d) to the table top, or kInf.
    float floor_distance(const Vec3& o, const Vec3& d) const {
        const auto& f = c_.scene->floor;
        if (!f || d.y() >= 0.0f || o.y() <= f->y) {
            return kInf;
        }
        float t = (f->y - o.y()) / d.y();
        Vec3 p = o + t * d;
        if (std::abs(p.x() - f->cx) > f->half_size || std::abs(p.z() - f->cz) > f->half_size) {
            return kInf;
        }
        return t;
    }

    // Transmittance from outside point o along d through the body (0 if a refracting
    // boundary is in the way: with a wall, any line through its hull meets glass or medium).
    bool shadow_through_body(const Vec3& o, const Vec3& d, SampledSpectrum* tr) const {
        float t0, t1;
        Vec3 n0, n1;
        const Shape& blocker = wall_ ? hull_ : c_.scene->body.shape;
        if (blocker.intersect(o, d, &t0, &t1, &n0, &n1) && t1 > c_.eps) {
            if (!c_.matched) {
                return false;
            }
            const float in = std::max(t0, 0.0f);
            *tr *= transmittance(o + in * d, d, t1 - in);
        }
        return true;
    }

    // See trace_path (path_tracer_impl.h).
    SampledSpectrum trace(Vec3 o,
                          Vec3 d,
                          Rng& rng,
                          uint64_t* vertices,
                          const SampledSpectrum& r_init = SampledSpectrum::Ones(),
                          bool split_first = false,
                          const float* strata = nullptr) const {
        Path p;
        p.strata = strata;
        p.strata_left = strata != nullptr ? detail::kBssrdfStrata : 0;
        p.o = o;
        p.d = d;
        p.r = r_init;
        if (guide_) {
            // Before any medium event both strategies have the same pdf.
            p.rg = r_init;
            p.walk_guided = rng.uniform_float() < guide_c_;
        }
        p.vertices = vertices;
        p.split_first = split_first;
        // One event per step, until the path escapes, is absorbed or is killed by roulette.
        while (p.inside ? medium_step(p, rng) : outside_step(p, rng)) {
        }
        return p.radiance;
    }

private:
    // The state of one path between events.
    struct Path {
        Vec3 o = Vec3::Zero();                           // position
        Vec3 d = Vec3::Zero();                           // direction, |d| = 1
        SampledSpectrum beta = SampledSpectrum::Ones();  // f_i / p_hero of the path so far
        SampledSpectrum r = SampledSpectrum::Ones();     // path-pdf ratios p_i / p_hero
        SampledSpectrum radiance = SampledSpectrum::Zero();
        bool inside = false;   // in the body's medium
        bool in_wall = false;  // in the glass wall (Body::wall); else in air when !inside
        int wall_crossings = 0;
        bool mis = false;         // the last vertex did NEE and the path since can be reached by it
        float pre_r_mean = 1.0f;  // mean(r) before the last vertex's direction was sampled
        float seg_pdf0 = 1.0f;    // hero pdf of the path since the last vertex
        float rnee_pdf = 0.0f;    // refractive-NEE pdf of the last exit (0: not reachable)
        bool from_scatter = false;  // the current segment starts at a scattering vertex
        Vec3 last_scatter = Vec3::Zero();
        bool split_first = false;  // split at the next body hit (see trace)
        bool deep = false;         // zoned similarity: the current vertex lies in the deep zone
        int64_t scatters = 0;      // medium scattering vertices so far (hero_after)
        bool hero_only = false;    // hero_after: only the hero wavelength is carried on
        const float* strata = nullptr;  // stratified numbers for the first BSSRDF vertex
        int strata_left = 0;
        // Splitting factor of this path's weight (bssrdf_entry): roulette divides it out, so
        // that a split path survives as often as the unsplit one would.
        float split = 1.0f;
        int64_t depth = 0;
        int splits = 0;  // depth_window: nesting of the splits this path descends from
        // Guiding (RenderParams::guiding): the current flight starts at a scattering vertex
        // whose direction came from the mixture of phase and Dwivedi sampling; which of the two
        // drew it, the direction's cosine to the vertex's outward normal, and every
        // wavelength's phase value for it (the flight's end applies the mixture's weights).
        bool guided = false;
        bool walk_guided = false;  // this path's strategy: guided (else classical)
        // Path-pdf ratios of the guided strategy p_{i,g} / p_chosen (`r` holds the classical
        // strategy's, p_{i,c} / p_chosen); the estimator's mixture is (1 − c) r + c rg (mix).
        SampledSpectrum rg = SampledSpectrum::Zero();
        bool seg_dw = false;
        float seg_mu0 = 0.0f;
        SampledSpectrum seg_ph = SampledSpectrum::Zero();
        uint64_t* vertices = nullptr;  // vertex counter of the caller
    };

    // The next random number of the path's first BSSRDF vertex: from the pixel's stratified
    // set while it lasts (trace_path), then from the generator.
    static float draw(Path& p, Rng& rng) {
        if (p.strata_left > 0) {
            --p.strata_left;
            return p.strata[detail::kBssrdfStrata - 1 - p.strata_left];
        }
        return rng.uniform_float();
    }

    // Counts a vertex; false when it exceeds the depth limit (the path ends there).
    bool count_vertex(Path& p) const {
        ++*p.vertices;
        return !(c_.max_depth > 0 && ++p.depth > c_.max_depth);
    }

    // Where a flight of length t from p.o along p.d ends: inside the body (`scatter`), or else
    // at the distance `tb` where the ray leaves it, with the normal `n` there. A flight that
    // ends strictly inside the (convex) body cannot have crossed its boundary, so the exit
    // intersection is only needed otherwise.
    struct Flight {
        bool scatter;
        float tb;
        Vec3 n;
    };

    static Flight fly(const Body& body, const Path& p, float t) {
        Flight f{t < kInf && body.shape.contains(p.o + t * p.d), 0.0f, Vec3::Zero()};
        if (!f.scatter) {
            float t0, t1;
            Vec3 n0;
            const bool hit = body.shape.intersect(p.o, p.d, &t0, &t1, &n0, &f.n);
            f.tb = hit ? std::max(t1, 0.0f) : 0.0f;
            f.scatter = t < f.tb;
        }
        return f;
    }

    // Inside the body: a free flight sampled with the hero's σ_t, t = −ln(1 − ξ) / σ_t,0,
    // which ends at a scattering vertex or at the boundary (fly).
    bool medium_step(Path& p, Rng& rng) const {
        if (p.guided) {
            return guided_medium_step(p, rng);
        }
        if (pm_deep_) {
            return zoned_medium_step(p, rng);
        }
        const Body& body = c_.scene->body;
        float u = rng.uniform_float();
        // 1 − u is exact for u = k 2^-24, so log(1 − u) loses nothing to log1p.
        float t = pm_.sigma_t[0] > 0.0f ? -std::log(1.0f - u) * pm_.inv_sigma_t0 : kInf;
        const auto [scatter, tb, n1] = fly(body, p, t);
        if (scatter) {
            return scatter_vertex(p, t, rng);
        }
        reach_boundary(p, tb, (-pm_.sigma_t * tb).exp(), n1, rng);
        return true;
    }

    // RenderParams::guiding (see renderer.h, DwivediGuiding). Two strategies for the walk in
    // the body, chosen once per path (trace): the classical one (phase function, free flight
    // σ_t) with probability 1 − c, the guided one with probability c, whose vertices draw
    // Dwivedi's direction about the nearest boundary point's outward normal with probability
    // a, the phase function's otherwise, and always the stretched distance σ_t (1 − μ0/ν0)
    // (guiding_impl.h; a = 0 is distance-only guiding, which for a forward phase and ν0 >> 1
    // is close to the zero-variance kernel ph(ω) / (1 − μ0/ν0) itself). Both strategies' path pdfs
    // are carried for every wavelength (r, rg) and the estimator is the balance heuristic over
    // (wavelength, strategy), one sample (Veach 1997 §9.2.4): f / ((1 − c) p_{i,c} + c p_{i,g})
    // averaged over the wavelengths as in the default's spectral MIS. A weight is then at most f /
    // ((1 − c) p_c), the classical walk's weight over 1 − c (≈ albedo^n / (1 − c)): the path-level
    // combination keeps the weights bounded where a per-vertex mixture of a forward phase function
    // and Dwivedi's directions multiplies ratios of mean 1 along ~600 vertices into a heavy-tailed
    // product (measured: a furnace slab τ = 20, g = 0.5 gave R + T = 0.67 ± 0.05 at 4e4 paths).
    //
    // ν0 per wavelength: given (each wavelength's own mean free paths), or from its transport
    // albedo α' = σ_s (1 − g) / σ_t' (σ_t' = σ_s (1 − g) + σ_a): the isotropic eigenvalue ν0'
    // of α' (d'Eon & Křivánek 2020 eq. 67) gives the importance e^{−σ_t' z / ν0'} of the
    // similarity medium, i.e. ν0 = ν0' σ_t / σ_t' in the true medium's mean free paths (for
    // milk ≈ 180: nearly uniform directions, the weak guiding that the references predict for
    // a reduced albedo near 1).
    void init_guiding() {
        guide_ = true;
        guide_c_ = c_.guide_probability;
        guide_a_ = c_.guide_direction_probability;
        for (int i = 0; i < kN; ++i) {
            double nu = c_.guide_nu0;
            if (!(nu > 1.0)) {
                const double st = pm_.sigma_t[i], ss = pm_.sigma_s[i];
                const double ssr = ss * (1.0 - pm_.g[i]);
                const double str = ssr + (st - ss);
                nu = str > 0.0 ? detail::dwivedi_nu0(ssr / str) * st / str : 1e6;
            }
            nu = std::clamp(nu, 1.0 + 1e-4, 1e6);
            nu_[i] = static_cast<float>(nu);
            lg_[i] = static_cast<float>(detail::dwivedi_log(nu));
            inv_nu_[i] = static_cast<float>(1.0 / nu);
            // Solid-angle pdf 1 / (2π L (ν0 − μ0)) = dw_norm / (ν0 − μ0).
            dw_norm_[i] = static_cast<float>(0.5 / std::numbers::pi / detail::dwivedi_log(nu));
        }
    }

    // Every wavelength's pdf under the guided strategy (per unit solid angle) of leaving a
    // vertex at x in direction w and flying a length s without an event, whose phase value ph
    // is given: ((1 − a) ph + a p_D(μ0)) e^{−σ_t (1 − μ0/ν0) s}. (The classical strategy's is
    // ph e^{−σ_t s}.) For NEE's balance heuristic against the unidirectional path.
    SampledSpectrum guided_pdf(const Vec3& x,
                               const Vec3& w,
                               const SampledSpectrum& ph,
                               float s) const {
        const float mu0 = w.dot(detail::nearest_outward_normal(c_.scene->body.shape, x));
        const SampledSpectrum st = 1.0f - mu0 * inv_nu_;
        const SampledSpectrum pd = dw_norm_ / (nu_ - mu0);
        return ((1.0f - guide_a_) * ph + guide_a_ * pd) * (-pm_.sigma_t * st * s).exp();
    }

    // A flight from a scattering vertex with guiding on (Path::guided): its distance from the
    // path's strategy (the free flight σ_t,0, or the guided walk's stretched σ_t,0 s_0 with
    // s = 1 − μ0/ν0), then per wavelength the transport f_i = ph_i σ_s,i e^{−σ_t,i t} at a
    // vertex (ph_i e^{−σ_t,i t} at the boundary, t its distance), the classical pdf
    // q_c,i = ph_i σ_t,i e^{−σ_t,i t} (ph_i e^{−σ_t,i t}) and the guided one
    // q_g,i = ((1 − a) ph_i + a p_D,i) σ_t,i s_i e^{−σ_t,i s_i t} (without σ_t,i s_i at the
    // boundary); β gets f / q_0 and r, rg the ratios q_c / q_0,
    // q_g / q_0, q_0 the hero's pdf under this path's strategy. The exponentials are scaled by
    // the hero's larger one (no underflow for long stretched flights).
    bool guided_medium_step(Path& p, Rng& rng) const {
        p.guided = false;
        const Body& body = c_.scene->body;
        const SampledSpectrum st = 1.0f - p.seg_mu0 * inv_nu_;
        const float sigma0 = pm_.sigma_t[0] * (p.walk_guided ? st[0] : 1.0f);
        const float u = rng.uniform_float();
        float t = sigma0 > 0.0f ? -std::log(1.0f - u) / sigma0 : kInf;
        const auto [scatter, tb, n1] = fly(body, p, t);
        const float len = scatter ? t : tb;
        const SampledSpectrum ea = -pm_.sigma_t * len;
        const SampledSpectrum eb = ea * st;
        const float top = std::max(ea[0], eb[0]);
        const SampledSpectrum ta = (ea - top).exp();
        const SampledSpectrum pd = dw_norm_ / (nu_ - p.seg_mu0);
        SampledSpectrum f = p.seg_ph * ta;
        SampledSpectrum qc = f;
        SampledSpectrum qg = ((1.0f - guide_a_) * p.seg_ph + guide_a_ * pd) * (eb - top).exp();
        if (scatter) {
            f *= pm_.sigma_s;
            qc *= pm_.sigma_t;
            qg *= pm_.sigma_t * st;
        }
        if (p.hero_only) {
            for (int i = 1; i < kN; ++i) {
                f[i] = qc[i] = qg[i] = 0.0f;
            }
        }
        const float q0 = p.walk_guided ? qg[0] : qc[0];
        if (!(q0 > 0.0f)) {
            return false;
        }
        const float inv = 1.0f / q0;
        p.beta *= f * inv;
        p.r *= qc * inv;
        p.rg *= qg * inv;
        if (scatter) {
            p.o += t * p.d;
            return scatter_at(p, rng);
        }
        p.seg_pdf0 = q0 * std::exp(top);  // the hero's pdf of the segment (escape's MIS)
        reach_boundary(p, tb, SampledSpectrum::Ones(), n1, rng);
        return true;
    }

    // Zoned similarity (TraceContext::deep_medium): the flight crosses at most three pieces,
    // exact [0, a), similarity [a, b) (the ray's interval in the deep zone's convex shape) and
    // exact [b, exit). The hero's optical depth to the event, −ln(1 − ξ), is spent piece by
    // piece, so the event's density is σ_t,0(t) e^{−∫σ_t,0}, the free-flight density of the
    // piecewise-homogeneous medium, exactly; every wavelength's ratio uses its own optical
    // depth over the same pieces.
    bool zoned_medium_step(Path& p, Rng& rng) const {
        const Body& body = c_.scene->body;
        const PathMedium& deep = *pm_deep_;
        float tau = -std::log(1.0f - rng.uniform_float());
        // Most flights of a deep path start and end in the (convex) deep zone: then the
        // segment lies in it and no intersection is needed (as medium_step's test).
        if (deep.sigma_t[0] > 0.0f && c_.zone_inner.contains(p.o)) {
            const float t = tau * deep.inv_sigma_t0;
            if (c_.zone_inner.contains(p.o + t * p.d)) {
                return zoned_scatter(p, t, deep.sigma_t * t, true, rng);
            }
        }
        SampledSpectrum od = SampledSpectrum::Zero();
        float start = 0.0f;
        float a, b;
        Vec3 na, nb;
        if (c_.zone_inner.intersect(p.o, p.d, &a, &b, &na, &nb) && b > 0.0f) {
            a = std::max(a, 0.0f);
            const float exact_depth = pm_.sigma_t[0] * a;
            if (tau < exact_depth) {
                const float t = tau * pm_.inv_sigma_t0;
                return zoned_scatter(p, t, od + pm_.sigma_t * t, false, rng);
            }
            tau -= exact_depth;
            od += pm_.sigma_t * a;
            const float deep_depth = deep.sigma_t[0] * (b - a);
            if (tau < deep_depth) {
                const float t = a + tau * deep.inv_sigma_t0;
                return zoned_scatter(p, t, od + deep.sigma_t * (t - a), true, rng);
            }
            tau -= deep_depth;
            od += deep.sigma_t * (b - a);
            start = b;
        }
        // The exact piece from `start` to the boundary (as medium_step).
        float t = pm_.sigma_t[0] > 0.0f ? start + tau * pm_.inv_sigma_t0 : kInf;
        const auto [scatter, tb, n1] = fly(body, p, t);
        if (scatter) {
            return zoned_scatter(p, t, od + pm_.sigma_t * (t - start), false, rng);
        }
        od += pm_.sigma_t * std::max(tb - start, 0.0f);
        reach_boundary(p, tb, (-od).exp(), n1, rng);
        return true;
    }

    // A zoned flight's scattering vertex at distance t, `od` the optical depths to it:
    // f_i = σ_s,i T_i and hero pdf σ_t,0 T_0 with the coefficients of the zone it lies in.
    bool zoned_scatter(Path& p, float t, const SampledSpectrum& od, bool deep, Rng& rng) const {
        const PathMedium& m = deep ? *pm_deep_ : pm_;
        SampledSpectrum e = (od[0] - od).exp();  // T_i / T_0
        p.beta *= m.ss_ratio * e;
        p.r *= m.st_ratio * e;
        p.o += t * p.d;
        p.deep = deep;
        return scatter_at(p, rng);
    }

    // RenderParams::depth_window: a weight window on the path's expected contribution
    // w = (β η² / mean(r))_max e^{−σ_tr z}, z the vertex's depth below the body's surface and
    // σ_tr = sqrt(3 σ_a (σ_s (1 − g) + σ_a)) the hero's diffusion attenuation: the fluence of
    // light entering a diffusing half-space falls as e^{−σ_tr z}, so this approximates the
    // adjoint of the camera path (Vorba & Křivánek 2016, "Adjoint-driven Russian roulette
    // and splitting in light transport simulation", with the diffusion solution as the
    // adjoint). Below kWindowLow the path is roulette-d to kWindowSurvive, above kWindowHigh
    // it is split into n = ceil(w / kWindowSurvive) <= kMaxSplit copies of weight β / n, each
    // traced on with the same generator. Unbiased (survivors are divided by their survival
    // probability, copies share the weight); deterministic given the seed.
    static constexpr float kWindowLow = 0.25f, kWindowSurvive = 0.5f, kWindowHigh = 2.0f;
    static constexpr int kMaxSplit = 8, kMaxSplitNesting = 12;

    bool depth_window(Path& p, float scale, Rng& rng) const {
        const float z = std::max(0.0f, detail::depth_below_surface(c_.scene->body.shape, p.o));
        const float imp = std::exp(-sigma_tr0_ * z);
        const float w = p.beta.maxCoeff() * scale / mix(p).mean() * imp;
        if (!(w > 0.0f)) {
            return false;
        }
        if (w < kWindowLow) {
            const float q = w / kWindowSurvive;
            if (rng.uniform_float() >= q) {
                return false;
            }
            p.beta /= q;
            return true;
        }
        if (w > kWindowHigh && p.splits < kMaxSplitNesting) {
            const int n = std::min(kMaxSplit, static_cast<int>(std::ceil(w / kWindowSurvive)));
            p.beta /= static_cast<float>(n);
            ++p.splits;
            for (int i = 1; i < n; ++i) {
                Path q = p;
                q.radiance = SampledSpectrum::Zero();
                while (q.inside ? medium_step(q, rng) : outside_step(q, rng)) {
                }
                p.radiance += q.radiance;
            }
        }
        return true;
    }

    // RenderParams::hero_after: from this vertex on, the path's contributions are weighted 1
    // for the hero wavelength and 0 for the others (β_i = r_i = 0 for i > 0, so that
    // β L / mean(r) = kN β_0 L / r_0 and spectrum_to_rgb's 1/kN leave f_0 / p_0). For a path
    // of this many scattering vertices or more every technique (every choice of hero) uses the
    // same rule, so the weights of the kN techniques still sum to one for each (path, λ): the
    // path's own length picks the weighting, and the estimator stays unbiased (Veach 1997,
    // §9.2.2: any weights that sum to one over the techniques). NEE and phase sampling of the
    // same path see the same length, so their balance heuristic is unchanged.
    static void to_hero_only(Path& p) {
        p.hero_only = true;
        const float b0 = p.beta[0], r0 = p.r[0], g0 = p.rg[0];
        p.beta = SampledSpectrum::Zero();
        p.r = SampledSpectrum::Zero();
        p.rg = SampledSpectrum::Zero();
        p.beta[0] = b0;
        p.r[0] = r0;
        p.rg[0] = g0;
    }

    // The path-pdf ratios of the estimator's techniques: the classical ones, or with guiding
    // the strategies' mixture (1 − c) p_{i,c} / p_chosen + c p_{i,g} / p_chosen.
    SampledSpectrum mix(const Path& p) const {
        return guide_ ? SampledSpectrum((1.0f - guide_c_) * p.r + guide_c_ * p.rg) : p.r;
    }

    // The medium at the path's current vertex (the deep zone's under zoned similarity).
    const PathMedium& vertex_medium(const Path& p) const { return p.deep ? *pm_deep_ : pm_; }

    // Transmittance along x + s' w, s' in [0, s], inside the body: e^{−σ_t s}, or with zoned
    // similarity the deep zone's σ_t over the ray's interval in it.
    SampledSpectrum transmittance(const Vec3& x, const Vec3& w, float s) const {
        if (!pm_deep_) {
            return (-pm_.sigma_t * s).exp();
        }
        float a, b;
        Vec3 na, nb;
        float in_deep = 0.0f;
        if (c_.zone_inner.intersect(x, w, &a, &b, &na, &nb)) {
            in_deep = std::max(0.0f, std::min(b, s) - std::max(a, 0.0f));
        }
        return (-(pm_.sigma_t * (s - in_deep) + pm_deep_->sigma_t * in_deep)).exp();
    }

    // Scattering vertex at distance t: f_i = σ_s,i T_i, hero pdf σ_t,0 T_0; next-event
    // estimation (to the probe in a matched body, through the boundary near a face
    // otherwise); a new direction; then roulette, after NEE, on the weight the continued path
    // carries.
    bool scatter_vertex(Path& p, float t, Rng& rng) const {
        SampledSpectrum e = (-pm_.dsig * t).exp();  // T_i / T_0
        p.beta *= pm_.ss_ratio * e;
        p.r *= pm_.st_ratio * e;
        if (guide_) {
            p.rg *= pm_.st_ratio * e;  // a flight from the boundary: the same for both strategies
        }
        p.o += t * p.d;
        return scatter_at(p, rng);
    }

    // The vertex at p.o (its flight's ratios applied): NEE, the phase, roulette.
    bool scatter_at(Path& p, Rng& rng) const {
        if (!count_vertex(p)) {
            return false;
        }
        if (c_.hero_after >= 0 && !p.hero_only && ++p.scatters > c_.hero_after) {
            to_hero_only(p);
        }
        const PathMedium& m = vertex_medium(p);
        if (c_.matched) {
            p.radiance += nee_medium(m, p.o, p.d, p.beta, p.r, p.rg, rng);
        } else if (refractive_nee_ && near_boundary(p.o)) {
            p.radiance += nee_refractive(m, p.o, p.d, p.beta, p.r, p.rg, rng);
        }
        p.last_scatter = p.o;
        p.from_scatter = true;
        sample_phase(m, p, rng);
        renormalise(&p.beta, &p.r, &p.pre_r_mean, &p.rg);
        // Hero only: mean(r) is r_0 / kN, so the survival weight is β_0 η² / r_0 (as the
        // single-wavelength estimator's), not kN times it.
        const float scale = p.hero_only ? inside_scale_ / kN : inside_scale_;
        if (c_.depth_window) {
            return depth_window(p, scale, rng);
        }
        return roulette(&p.beta, mix(p), scale, rng);
    }

    // The direction after a scattering vertex, sampled from the hero's phase function; the
    // other wavelengths' phase values enter β and r as ratios to the hero's.
    void sample_phase(const PathMedium& m, Path& p, Rng& rng) const {
        if (guide_) {
            guided_direction(m, p, rng);
            return;
        }
        SampledSpectrum ph;
        float mu = m.sample_hero(rng, &ph, p.hero_only);
        Vec3 nd = direction_from_cosine(p.d, mu, rng.uniform_float());
        nd *= 1.5f - 0.5f * nd.squaredNorm();  // Newton step: no drift off |d| = 1
        float ph0 = ph[0];
        p.pre_r_mean = p.r.mean();
        if (!m.grey_phase && !p.hero_only) {
            SampledSpectrum q = ph * (1.0f / ph0);
            p.beta *= q;
            p.r *= q;
        }
        p.seg_pdf0 = ph0;
        p.mis = c_.matched;
        p.d = nd;
    }

    // RenderParams::guiding: the direction from the hero's mixture, Dwivedi's pdf about the
    // outward normal n of the nearest boundary point with probability a (guiding_impl.h), the
    // phase function otherwise; the weights wait for the flight's end (guided_medium_step),
    // which needs the distance as well.
    void guided_direction(const PathMedium& m, Path& p, Rng& rng) const {
        const Vec3 n = detail::nearest_outward_normal(c_.scene->body.shape, p.o);
        SampledSpectrum ph;
        Vec3 nd;
        // The classical strategy draws the phase function alone.
        p.seg_dw = p.walk_guided && rng.uniform_float() < guide_a_;
        if (p.seg_dw) {
            const float mu0 =
                static_cast<float>(detail::dwivedi_sample(nu_[0], lg_[0], rng.uniform_float()));
            nd = direction_from_cosine(n, mu0, rng.uniform_float());
            nd *= 1.5f - 0.5f * nd.squaredNorm();
            ph = m.eval_all(p.d.dot(nd));
        } else {
            const float mu = m.sample_hero(rng, &ph, p.hero_only);
            nd = direction_from_cosine(p.d, mu, rng.uniform_float());
            nd *= 1.5f - 0.5f * nd.squaredNorm();
        }
        p.seg_mu0 = std::clamp(nd.dot(n), -1.0f, 1.0f);
        p.seg_ph = ph;
        p.guided = true;
        p.pre_r_mean = mix(p).mean();
        p.seg_pdf0 = 1.0f;  // set at the flight's end
        p.mis = c_.matched;
        p.d = nd;
    }

    // The flight reached the boundary at distance tb (outward normal n): the transmittance
    // there, then the dielectric boundary (a matched body is simply left).
    void reach_boundary(
        Path& p, float tb, const SampledSpectrum& tr, const Vec3& n, Rng& rng) const {
        p.beta *= tr / tr[0];
        p.r *= tr / tr[0];
        if (guide_) {
            p.rg *= tr / tr[0];
        }
        p.seg_pdf0 *= tr[0];
        p.o += tb * p.d;
        if (c_.matched) {
            p.inside = false;
            return;
        }
        // With a wall, the medium's top face is its free surface (air beyond); the glass lines
        // the rest (GlassWall).
        const Region to = wall_ && !(n.y() > 0.5f) ? Region::kWall : Region::kOutside;
        float f = 0.0f;
        bool refracted =
            boundary(n, c_.scene->body.ior, c_.scene->body.index(to), &p.d, &p.beta, rng, &f);
        if (refracted) {
            p.inside = false;
            p.in_wall = to == Region::kWall;
        }
        p.mis = false;
        // A path that left straight from a scattering vertex through the boundary could also
        // have come from refractive NEE there: its pdf (per inside direction) enters the MIS
        // weight at the environment.
        p.rnee_pdf = 0.0f;
        if (refracted && p.from_scatter && refractive_nee_ && to == Region::kOutside) {
            p.rnee_pdf = refractive_nee_pdf(p.last_scatter, p.o, p.d) / (1.0f - f);
        }
        p.from_scatter = false;
    }

    // Outside: the nearest of body, table and environment.
    bool outside_step(Path& p, Rng& rng) const {
        if (wall_) {
            return wall_step(p, rng);
        }
        float t0, t1;
        Vec3 n0, n1;
        float t_body = kInf;
        if (c_.scene->body.shape.intersect(p.o, p.d, &t0, &t1, &n0, &n1) && t0 > c_.eps) {
            t_body = t0;
        }
        float t_floor = floor_distance(p.o, p.d);
        if (t_body == kInf && t_floor == kInf) {
            escape(p);
            return false;
        }
        p.rnee_pdf = 0.0f;
        if (t_body < t_floor) {
            return hit_body(p, t_body, n0, rng);
        }
        return floor_vertex(p, t_floor, rng);
    }

    // The path leaves to the environment: its radiance, weighted by the balance heuristic
    // against the NEE that could have made the same path (to the probe from the last vertex,
    // or refractive NEE through the boundary).
    void escape(Path& p) const {
        SampledSpectrum le = env_radiance(c_.env->eval(p.d));
        float denom = mix(p).mean();
        if (p.mis) {
            denom += c_.env->pdf(p.d) * p.pre_r_mean / p.seg_pdf0;
        } else if (p.rnee_pdf > 0.0f) {
            denom += p.rnee_pdf * p.pre_r_mean / p.seg_pdf0;
        }
        p.radiance += p.beta * le / denom;
    }

    // The body's surface at distance t_body (outward normal n), from outside.
    bool hit_body(Path& p, float t_body, const Vec3& n, Rng& rng) const {
        p.o += t_body * p.d;
        if (c_.bssrdf != nullptr) {
            return bssrdf_entry(p, n, rng);
        }
        if (c_.matched) {
            p.inside = true;
        } else if (p.split_first) {
            p.split_first = false;
            return split_at_body(p, n, c_.scene->body.ior, Region::kBody, rng);
        } else {
            p.inside = boundary(n, 1.0f, c_.scene->body.ior, &p.d, &p.beta, rng);
            p.mis = false;
        }
        return true;
    }

    // With a glass wall (Body::wall), in air or in the glass: the nearest of the next crossing
    // of a surface (Body::next_crossing: air/glass, glass/medium, the medium's free surface),
    // the table, and the environment. A crossing is a smooth dielectric interface between the
    // regions' indices (boundary()); the camera ray's first one is split (split_at_body).
    bool wall_step(Path& p, Rng& rng) const {
        const Body& body = c_.scene->body;
        const Region from = p.in_wall ? Region::kWall : Region::kOutside;
        Crossing x;
        const bool hit = body.next_crossing(p.o, p.d, from, c_.eps, &x);
        const float t_floor = p.in_wall ? kInf : floor_distance(p.o, p.d);
        if (!hit && t_floor == kInf) {
            if (p.in_wall) {
                return false;  // unreachable: a ray in the glass leaves its hull
            }
            escape(p);
            return false;
        }
        p.rnee_pdf = 0.0f;
        if (!hit || t_floor < x.t) {
            return floor_vertex(p, t_floor, rng);
        }
        p.o += x.t * p.d;
        if (++p.wall_crossings > kMaxWallCrossings) {
            return false;
        }
        const float eta_from = body.index(from);
        const float eta_to = body.index(x.to);
        if (p.split_first && from == Region::kOutside) {
            p.split_first = false;
            return split_at_body(p, x.normal, eta_to / eta_from, x.to, rng);
        }
        if (boundary(x.normal, eta_from, eta_to, &p.d, &p.beta, rng)) {
            p.inside = x.to == Region::kBody;
            p.in_wall = x.to == Region::kWall;
        }
        p.mis = false;
        return true;
    }

    // The first hit of a refracting surface from air (relative index eta, into region `to`),
    // split: the reflected branch (weight F) is traced as its own path, and this path goes on
    // refracted (weight (1 − F) / η²).
    bool split_at_body(Path& p, const Vec3& n, float eta, Region to, Rng& rng) const {
        Vec3 nn = p.d.dot(n) < 0.0f ? n : Vec3(-n);
        float cos_i = std::min(1.0f, -p.d.dot(nn));
        float cos_t;
        float f = fresnel_dielectric(cos_i, eta, &cos_t);
        Vec3 refl = (p.d + 2.0f * cos_i * nn).normalized();
        p.radiance += p.beta * f * trace(p.o, refl, rng, p.vertices, mix(p));
        if (!(f < 1.0f)) {
            return false;
        }
        p.d = (p.d / eta + (cos_i / eta - cos_t) * nn).normalized();
        p.beta *= (1.0f - f) / (eta * eta);
        p.inside = to == Region::kBody;
        p.in_wall = to == Region::kWall;
        p.mis = false;
        return true;
    }

    // BSSRDF mode (RenderParams::bssrdf; the model of hdr/render/bssrdf.h): at the body's
    // surface x_o (outward normal n) the path is reflected (Fresnel, split at the camera
    // ray's first hit as split_at_body) or goes on with the exit factor π W(μ_o) of the
    // separable BSSRDF divided by the probability of that choice; then an entry point x_i is
    // sampled from the profile (bssrdf_probe).
    bool bssrdf_entry(Path& p, const Vec3& n, Rng& rng) const {
        const float cos_o = std::clamp(-p.d.dot(n), 0.0f, 1.0f);
        const float eta = c_.scene->body.ior;
        float cos_t;
        const float f = eta != 1.0f ? fresnel_dielectric(cos_o, eta, &cos_t) : 0.0f;
        const Vec3 refl = (p.d + 2.0f * cos_o * n).normalized();
        float choice = 1.0f;
        if (p.split_first) {
            p.split_first = false;
            if (f > 0.0f) {
                p.radiance += p.beta * f * trace(p.o, refl, rng, p.vertices, mix(p));
            }
        } else if (rng.uniform_float() < f) {
            p.d = refl;
            p.mis = false;
            return true;
        } else {
            choice = 1.0f - f;
        }
        if (!(1.0f - f > 0.0f)) {
            return false;
        }
        // π W(μ_o) / (1 − F) = π V(μ_o) for the chosen transmission; π W with the split.
        p.beta *= (kPi * (choice < 1.0f ? 1.0f : 1.0f - f)) * exit_ratios(cos_o);
        if (p.strata_left < detail::kBssrdfStrata || c_.bssrdf_probes <= 1) {
            return bssrdf_probe(p, n, rng);
        }
        // A camera ray's first exit point: bssrdf_probes entry points, each a path of its own
        // with its share of the weight and its own stratified numbers.
        const int k = c_.bssrdf_probes;
        const float* strata = p.strata;
        p.beta /= static_cast<float>(k);
        p.split *= static_cast<float>(k);
        for (int j = 0; j < k; ++j) {
            Path q = p;
            q.radiance = SampledSpectrum::Zero();
            q.strata = strata + static_cast<size_t>(j) * detail::kBssrdfStrata;
            if (bssrdf_probe(q, n, rng)) {
                while (q.inside ? medium_step(q, rng) : outside_step(q, rng)) {
                }
            }
            p.radiance += q.radiance;
        }
        return false;
    }

    // The probe segments of pbrt-v4's TabulatedBSSRDF::SampleSp / PDF_Sp (src/pbrt/bssrdf.h;
    // King et al. 2013's projection along three axes): axis b of the frame (t, s, n) at x_o is
    // chosen with probability 0.1, 0.1, 0.8 (pbrt-v4: 1/4, 1/4, 1/2; on the milk glass, whose
    // surface is flat within the profile's reach except at the rim, a tangent probe mostly
    // misses or lands where R_d is small, and 0.1 renders with 1.46x the efficiency
    // 1/(noise² CPU-s) of 1/4: bench_render --noise), a radius r from the hero wavelength's profile
    // and an azimuth φ give a point in the plane through x_o normal to b, and the line along b
    // through it, within the sphere of radius R = max_radius() about x_o, meets the body in
    // up to two points, one chosen uniformly. The density of x_i per unit surface area is
    // then Σ_b P_b pdf_λ(r_b) |n_i · b| / hits_b (r_b the distance of x_i from x_o projected
    // along b, hits_b the intersections of b's segment through x_i: counted exactly, where
    // pbrt-v4 uses the sampled axis' count for all three); each wavelength's density enters
    // the path-pdf ratios (as pbrt-v4's r_u), so wavelengths and axes are combined by the
    // balance heuristic.
    int probe_hits(const Vec3& start, const Vec3& axis, float len, float* t, Vec3* n) const {
        float t0, t1;
        Vec3 n0, n1;
        if (!c_.scene->body.shape.intersect(start, axis, &t0, &t1, &n0, &n1)) {
            return 0;
        }
        int k = 0;
        if (t0 >= 0.0f && t0 <= len) {
            t[k] = t0;
            n[k++] = n0;
        }
        if (t1 >= 0.0f && t1 <= len && t1 > t0) {
            t[k] = t1;
            n[k++] = n1;
        }
        return k;
    }

    bool bssrdf_probe(Path& p, const Vec3& n_o, Rng& rng) const {
        const DiffuseProfile& prof = *c_.bssrdf;
        Vec3 frame[3];
        orthonormal_basis(n_o, &frame[0], &frame[1]);
        frame[2] = n_o;
        constexpr float kAxisProb[3] = {
            kTangentAxisProb, kTangentAxisProb, 1.0f - 2.0f * kTangentAxisProb};
        const float ua = draw(p, rng);
        const int a = ua < kAxisProb[0] ? 0 : (ua < 2.0f * kAxisProb[0] ? 1 : 2);
        const float u1 = draw(p, rng);
        const float u2 = draw(p, rng);
        const float r = prof.sample_radius(lambdas_[0], u1, u2, draw(p, rng));
        const float big_r = max_radius_;
        if (!(r < big_r)) {
            return false;
        }
        const float phi = 2.0f * kPi * draw(p, rng);
        const Vec3& b1 = frame[(a + 1) % 3];
        const Vec3& b2 = frame[(a + 2) % 3];
        const float len = 2.0f * std::sqrt(big_r * big_r - r * r);
        const Vec3 start =
            p.o + r * (std::cos(phi) * b1 + std::sin(phi) * b2) - 0.5f * len * frame[a];
        float th[2];
        Vec3 nh[2];
        const int hits = probe_hits(start, frame[a], len, th, nh);
        if (hits == 0) {
            return false;
        }
        const float upick = draw(p, rng);
        const int pick = hits == 2 && upick < 0.5f ? 1 : 0;
        const Vec3 pi = start + th[pick] * frame[a];
        const Vec3 ni = nh[pick];
        const Vec3 dx = pi - p.o;
        SampledSpectrum pdf = SampledSpectrum::Zero();
        for (int b = 0; b < 3; ++b) {
            const float along = dx.dot(frame[b]);
            const Vec3 across = dx - along * frame[b];
            const float rb = across.norm();
            if (!(rb < big_r)) {
                continue;
            }
            const float cos_b = std::abs(ni.dot(frame[b]));
            if (!(cos_b > 0.0f)) {
                continue;
            }
            int hb = hits;
            if (b != a) {
                const float lb = 2.0f * std::sqrt(big_r * big_r - rb * rb);
                float tb[2];
                Vec3 nb[2];
                hb = std::max(
                    1, probe_hits(p.o + across - 0.5f * lb * frame[b], frame[b], lb, tb, nb));
            }
            for (int i = 0; i < kN; ++i) {
                pdf[i] += kAxisProb[b] * prof.pdf(rb, ploc_[i]) * cos_b / hb;
            }
        }
        if (!(pdf[0] > 0.0f)) {
            return false;
        }
        const float dist = dx.norm();
        SampledSpectrum sp;
        for (int i = 0; i < kN; ++i) {
            sp[i] = prof.profile(dist, ploc_[i]);
        }
        p.beta *= sp / pdf[0];
        p.r *= pdf / pdf[0];
        p.o = pi + c_.eps * ni;
        if (!count_vertex(p)) {
            return false;
        }
        // The light arriving at x_i, weighted by W(μ_i) cos θ_i: next-event estimation and a
        // cosine-distributed direction, by the balance heuristic (as floor_vertex).
        const float w1 = draw(p, rng);
        const float w2 = draw(p, rng);
        p.radiance += nee_bssrdf(p.o, ni, p.beta, p.r, w1, w2);
        const float v1 = draw(p, rng);
        const float v2 = draw(p, rng);
        p.strata_left = 0;
        const float cos_i = std::sqrt(1.0f - v1);
        const float sin_i = std::sqrt(v1);
        const float psi = 2.0f * kPi * v2;
        Vec3 t1, t2;
        orthonormal_basis(ni, &t1, &t2);
        p.d = (sin_i * std::cos(psi) * t1 + sin_i * std::sin(psi) * t2 + cos_i * ni).normalized();
        p.beta *= kPi * transmission(cos_i) * exit_ratios(cos_i);
        p.pre_r_mean = p.r.mean();
        p.seg_pdf0 = cos_i / kPi;
        p.mis = true;
        p.inside = false;
        renormalise(&p.beta, &p.r, &p.pre_r_mean);
        return cos_i > 0.0f && roulette(&p.beta, p.r, kBssrdfRouletteScale * p.split, rng);
    }

    // V(μ) of the separable BSSRDF at the path's wavelengths (W = T V, bssrdf.h).
    SampledSpectrum exit_ratios(float mu) const {
        SampledSpectrum v;
        for (int i = 0; i < kN; ++i) {
            v[i] = c_.bssrdf->exit_ratio(mu, ploc_[i]);
        }
        return v;
    }

    // T(μ) = 1 − F: the body's Fresnel transmission at outside cosine μ.
    float transmission(float mu) const {
        const float eta = c_.scene->body.ior;
        float cos_t;
        return eta != 1.0f ? 1.0f - fresnel_dielectric(mu, eta, &cos_t) : 1.0f;
    }

    SampledSpectrum nee_bssrdf(const Vec3& o,
                               const Vec3& n,
                               const SampledSpectrum& beta,
                               const SampledSpectrum& r,
                               float u1,
                               float u2) const {
        LightProbe::Sample ls = c_.env->sample(u1, u2);
        const Vec3& w = ls.direction;
        const float cos_i = w.dot(n);
        if (!(ls.pdf > 0.0f) || !(cos_i > 0.0f) || floor_distance(o, w) < kInf) {
            return SampledSpectrum::Zero();
        }
        const SampledSpectrum wi = transmission(cos_i) * exit_ratios(cos_i);
        const float pb = cos_i / kPi;
        const float denom = (ls.pdf + pb) * r.mean();
        return beta * wi * cos_i * env_radiance(ls.radiance) / denom;
    }

    // Table top at distance t_floor: a Lambertian vertex with NEE, then a cosine-distributed
    // direction, and roulette.
    bool floor_vertex(Path& p, float t_floor, Rng& rng) const {
        p.o += t_floor * p.d;
        p.o.y() = c_.scene->floor->y;
        if (!count_vertex(p)) {
            return false;
        }
        p.radiance += nee_floor(p.o, p.beta, mix(p), rng);
        float u1 = rng.uniform_float();
        float u2 = rng.uniform_float();
        float cos_t = std::sqrt(1.0f - u1);
        float sin_t = std::sqrt(u1);
        float phi = 2.0f * kPi * u2;
        p.d = Vec3(sin_t * std::cos(phi), cos_t, sin_t * std::sin(phi));
        p.beta *= floor_albedo_;
        p.pre_r_mean = mix(p).mean();
        p.seg_pdf0 = cos_t / kPi;
        p.mis = true;
        return cos_t > 0.0f && roulette(&p.beta, mix(p), p.split, rng);
    }

    // Survival probability min(1, max_i w_i): w = β η² / mean(r), with the radiance scaling of
    // the boundary (β carries 1/η² while the path is inside) divided out, as pbrt-v4's
    // `etaScale` (PathIntegrator::Li): otherwise every camera path entering milk (η² ≈ 1.8)
    // would face a 45 % kill at its first vertex, a pure variance cost.
    static bool roulette(SampledSpectrum* beta,
                         const SampledSpectrum& r,
                         float eta_scale,
                         Rng& rng) {
        float q = std::min(1.0f, (*beta).maxCoeff() * eta_scale / r.mean());
        if (q < 1.0f) {
            if (!(q > 0.0f) || rng.uniform_float() >= q) {
                return false;
            }
            *beta /= q;
        }
        return true;
    }

    static void renormalise(SampledSpectrum* beta,
                            SampledSpectrum* r,
                            float* pre_r_mean,
                            SampledSpectrum* rg = nullptr) {
        float m = r->maxCoeff();
        if (rg != nullptr) {
            m = std::max(m, rg->maxCoeff());
        }
        if (m > 1e16f) {
            *beta /= m;
            *r /= m;
            *pre_r_mean /= m;
            if (rg != nullptr) {
                *rg /= m;
            }
        }
    }

    // Smooth dielectric boundary with normal n (either orientation) at the path's position,
    // from index eta_from to eta_to: reflect with probability F, else refract (radiance scales
    // by (η_from / η_to)² along the camera path). True if refracted (the caller changes the
    // path's region).
    bool boundary(const Vec3& n,
                  float eta_from,
                  float eta_to,
                  Vec3* d,
                  SampledSpectrum* beta,
                  Rng& rng,
                  float* fresnel = nullptr) const {
        Vec3 nn = d->dot(n) < 0.0f ? n : Vec3(-n);  // faces against d
        float cos_i = std::min(1.0f, -d->dot(nn));
        float eta = eta_to / eta_from;
        float cos_t;
        float f = fresnel_dielectric(cos_i, eta, &cos_t);
        if (fresnel != nullptr) {
            *fresnel = f;
        }
        if (rng.uniform_float() < f) {
            *d = (*d + 2.0f * cos_i * nn).normalized();
            return false;
        }
        *d = (*d / eta + (cos_i / eta - cos_t) * nn).normalized();
        float s = eta_from / eta_to;
        *beta *= s * s;
        return true;
    }

    // Cheap float pre-check of nee_patch (every medium vertex comes here): is x within the
    // reach of refractive NEE of the body's nearest face?
    bool near_boundary(const Vec3& x) const {
        const Shape& sh = c_.scene->body.shape;
        const Vec3 q = x - sh.center;
        if (wall_) {
            // Only the free surface (the top face) connects: see nee_patch.
            return sh.half_extent.y() - q.y() <= 1.001f * nee_delta_max_;
        }
        float near = kInf;
        switch (sh.kind) {
            case ShapeKind::kSphere:
                return false;
            case ShapeKind::kSlab:
                near = sh.half_extent.y() - std::abs(q.y());
                break;
            case ShapeKind::kBox:
                near = (sh.half_extent - q.cwiseAbs()).minCoeff();
                break;
            case ShapeKind::kCylinder:
                near = std::min(sh.half_extent.y() - std::abs(q.y()),
                                sh.radius - std::sqrt(q.x() * q.x() + q.z() * q.z()));
                break;
        }
        return near <= 1.001f * nee_delta_max_;
    }

    // The boundary patch refractive NEE connects through from x: the nearest face (a plane:
    // box and slab faces, cylinder caps) or the cylinder's side, and x's distance to it;
    // false when x is further than nee_delta_max_ (or 3 % of the radius, for the side).
    bool nee_patch(const Vec3& x, detail::Vec3d* n, double* delta, bool* side) const {
        const Shape& sh = c_.scene->body.shape;
        if (!near_boundary(x)) {
            return false;
        }
        const Vec3 qf = x - sh.center;
        const detail::Vec3d q = qf.cast<double>();
        const detail::Vec3d he = sh.half_extent.cast<double>();
        *side = false;
        *n = detail::Vec3d::Zero();
        auto face = [&](int axis) {
            double up = he[axis] - q[axis], down = he[axis] + q[axis];
            double dist = std::min(up, down);
            if (dist < *delta) {
                *delta = dist;
                *n = detail::Vec3d::Zero();
                (*n)[axis] = up <= down ? 1.0 : -1.0;
            }
        };
        *delta = std::numeric_limits<double>::infinity();
        switch (sh.kind) {
            case ShapeKind::kSphere:
                return false;
            case ShapeKind::kSlab:
                face(1);
                break;
            case ShapeKind::kBox:
                face(0);
                face(1);
                face(2);
                break;
            case ShapeKind::kCylinder: {
                face(1);
                double side_delta = sh.radius - std::sqrt(q.x() * q.x() + q.z() * q.z());
                if (side_delta < *delta) {
                    *delta = side_delta;
                    *side = true;
                    if (side_delta > 0.03 * sh.radius) {
                        return false;
                    }
                }
                break;
            }
        }
        if (wall_ && (*side || !(n->y() > 0.5))) {
            // Through the glass the connection would cross two more interfaces, which the
            // single-interface solution does not know: refractive NEE is off there (phase
            // sampling alone reaches those paths; unbiased), and stays on for the free surface.
            return false;
        }
        return *delta > 0.0 && *delta <= nee_delta_max_;
    }

    // The refractive connection from x to direction w (see refraction_impl.h), checked to
    // leave the body through the patch it was solved for. A deterministic function of
    // (x, w): the MIS weight of a phase-sampled exit re-runs it.
    bool refractive_connect(const Vec3& x, const Vec3& w, detail::RefractiveConnection* c) const {
        detail::Vec3d n;
        double delta;
        bool side;
        if (!nee_patch(x, &n, &delta, &side)) {
            return false;
        }
        const Shape& sh = c_.scene->body.shape;
        const double eta = c_.scene->body.ior;
        const detail::Vec3d xd = x.cast<double>();
        const detail::Vec3d wd = w.cast<double>();
        bool ok = side ? detail::connect_through_cylinder_side(
                             xd, sh.center.x(), sh.center.z(), sh.radius, wd, eta, 0.1, c)
                       : detail::connect_through_plane(xd, n, delta, wd, eta, c);
        if (!ok) {
            return false;
        }
        if (side) {
            n = detail::Vec3d(c->y.x() - sh.center.x(), 0.0, c->y.z() - sh.center.z()) / sh.radius;
        }
        float t0, t1;
        Vec3 n0, n1;
        if (!sh.intersect(x, c->d.cast<float>(), &t0, &t1, &n0, &n1)) {
            return false;
        }
        return std::abs(t1 - c->s) <= 1e-3 * c->s + 10.0 * c_.eps && n1.cast<double>().dot(n) > 0.5;
    }

    // Refractive NEE from scattering vertex x (direction of arrival d): a probe direction w,
    // the inside direction that refracts into it, Fresnel transmission, the n² radiance
    // scaling and |dw/dd|; balance heuristic against phase sampling of the same path (which
    // must then choose refraction, probability 1 − F), spectral as nee_medium.
    SampledSpectrum nee_refractive(const PathMedium& m,
                                   const Vec3& x,
                                   const Vec3& d,
                                   const SampledSpectrum& beta,
                                   const SampledSpectrum& r,
                                   const SampledSpectrum& rg,
                                   Rng& rng) const {
        float u1 = rng.uniform_float();
        float u2 = rng.uniform_float();
        LightProbe::Sample ls = c_.env->sample(u1, u2);
        detail::RefractiveConnection con;
        if (!(ls.pdf > 0.0f) || !refractive_connect(x, ls.direction, &con)) {
            return SampledSpectrum::Zero();
        }
        Vec3 y = con.y.cast<float>();
        if (floor_distance(y, ls.direction) < kInf) {
            return SampledSpectrum::Zero();
        }
        Crossing blocked;
        if (wall_ &&
            c_.scene->body.next_crossing(y, ls.direction, Region::kOutside, c_.eps, &blocked)) {
            return SampledSpectrum::Zero();  // the glass above the free surface is in the way
        }
        const float eta = c_.scene->body.ior;
        float cos_t;
        float ft = 1.0f - fresnel_dielectric(static_cast<float>(con.cos_i), 1.0f / eta, &cos_t);
        const Vec3 dir = con.d.cast<float>();
        SampledSpectrum tr = transmittance(x, dir, static_cast<float>(con.s));
        SampledSpectrum ph = m.eval_all(d.dot(dir));
        float p_nee = ls.pdf * static_cast<float>(con.jacobian);
        float denom = p_nee * r.mean() + ft * (r * ph * tr).mean();
        if (guide_) {
            const SampledSpectrum qg = guided_pdf(x, dir, ph, static_cast<float>(con.s));
            const float c = guide_c_;
            denom = p_nee * ((1.0f - c) * r + c * rg).mean() +
                    ft * ((1.0f - c) * r * ph * tr + c * rg * qg).mean();
        }
        if (!(denom > 0.0f)) {
            return SampledSpectrum::Zero();
        }
        return beta * ph * tr * (ft * eta * eta) * env_radiance(ls.radiance) / denom;
    }

    // The refractive-NEE pdf (per inside solid angle) of the path that left the body at y in
    // direction w straight from scattering vertex x, or 0 if NEE could not have made it.
    float refractive_nee_pdf(const Vec3& x, const Vec3& y, const Vec3& w) const {
        detail::RefractiveConnection con;
        if (!refractive_connect(x, w, &con)) {
            return 0.0f;
        }
        if ((con.y - y.cast<double>()).norm() > 1e-3 * con.s + 10.0 * c_.eps) {
            return 0.0f;  // a different path to the same direction (another face)
        }
        return c_.env->pdf(w) * static_cast<float>(con.jacobian);
    }

    SampledSpectrum nee_medium(const PathMedium& m,
                               const Vec3& o,
                               const Vec3& d,
                               const SampledSpectrum& beta,
                               const SampledSpectrum& r,
                               const SampledSpectrum& rg,
                               Rng& rng) const {
        float u1 = rng.uniform_float();
        float u2 = rng.uniform_float();
        LightProbe::Sample ls = c_.env->sample(u1, u2);
        if (!(ls.pdf > 0.0f)) {
            return SampledSpectrum::Zero();
        }
        const Vec3& w = ls.direction;
        float t0, t1;
        Vec3 n0, n1;
        float t_exit = 0.0f;
        if (c_.scene->body.shape.intersect(o, w, &t0, &t1, &n0, &n1)) {
            t_exit = std::max(t1, 0.0f);
        }
        if (floor_distance(o + t_exit * w, w) < kInf) {
            return SampledSpectrum::Zero();
        }
        SampledSpectrum tr = transmittance(o, w, t_exit);
        SampledSpectrum ph = m.eval_all(d.dot(w));
        float denom = ls.pdf * r.mean() + (r * ph * tr).mean();
        if (guide_) {
            const SampledSpectrum qg = guided_pdf(o, w, ph, t_exit);
            const float c = guide_c_;
            denom = ls.pdf * ((1.0f - c) * r + c * rg).mean() +
                    ((1.0f - c) * r * ph * tr + c * rg * qg).mean();
        }
        return beta * ph * tr * env_radiance(ls.radiance) / denom;
    }

    SampledSpectrum nee_floor(const Vec3& o,
                              const SampledSpectrum& beta,
                              const SampledSpectrum& r,
                              Rng& rng) const {
        float u1 = rng.uniform_float();
        float u2 = rng.uniform_float();
        LightProbe::Sample ls = c_.env->sample(u1, u2);
        const Vec3& w = ls.direction;
        if (!(ls.pdf > 0.0f) || w.y() <= 0.0f) {
            return SampledSpectrum::Zero();
        }
        SampledSpectrum tr = SampledSpectrum::Ones();
        if (!shadow_through_body(o, w, &tr)) {
            return SampledSpectrum::Zero();
        }
        float cos_t = w.y();
        float pb = cos_t / kPi;
        float denom = ls.pdf * r.mean() + pb * (r * tr).mean();
        return beta * floor_albedo_ * pb * tr * env_radiance(ls.radiance) / denom;
    }

    const Context& c_;
    PathMedium pm_;
    std::optional<PathMedium> pm_deep_;  // zoned similarity: the deep zone's medium
    float sigma_tr0_ = 0.0f;             // depth_window: the hero's diffusion attenuation
    // RenderParams::guiding (init_guiding): on, the Dwivedi technique's probability, and per
    // wavelength ν0, ln((ν0 + 1)/(ν0 − 1)), 1/ν0 and 1 / (2π ln(...)).
    bool guide_ = false;
    float guide_c_ = 0.0f;  // the guided strategy's share of the paths
    float guide_a_ = 0.0f;  // a guided vertex's probability of Dwivedi's direction
    SampledSpectrum nu_ = SampledSpectrum::Ones(), lg_ = SampledSpectrum::Ones(),
                    inv_nu_ = SampledSpectrum::Ones(), dw_norm_ = SampledSpectrum::Ones();
    SpectralBasis basis_;
    SampledSpectrum lambdas_;
    SampledSpectrum floor_albedo_ = SampledSpectrum::Zero();
    float nee_delta_max_ = 0.0f;
    bool refractive_nee_ = false;
    bool wall_ = false;          // the body is held in a glass wall (Body::wall)
    Shape hull_;                 // with a wall: its hull (Body::wall_hull)
    float inside_scale_ = 1.0f;  // η² of the body: the radiance scaling of a path inside it
    float max_radius_ = 0.0f;    // BSSRDF mode: R = the profile's probe_radius()
    std::array<DiffuseProfile::Location, kN> ploc_{};  // BSSRDF mode: the path's wavelengths
};

}  // namespace

namespace detail {

SampledSpectrum trace_path(const TraceContext& ctx,
                           const SampledSpectrum& lambdas,
                           const Eigen::Vector3f& o,
                           const Eigen::Vector3f& d,
                           Rng& rng,
                           uint64_t* vertices,
                           const SampledSpectrum& r_init,
                           bool split_first,
                           const float* strata) {
    return PathTracer(ctx, lambdas).trace(o, d, rng, vertices, r_init, split_first, strata);
}

}  // namespace detail
}  // namespace hdr::render
