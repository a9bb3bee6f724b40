// SPDX-License-Identifier: MIT
// Throughput of the medium renderer on the milk-glass scene (whole milk, 3.5 % fat, under the
// built-in sky): path vertices per second per core, mean path length, and the 2-thread /
// 1-thread scaling ratio. There is no third-party peer for this renderer in our dependencies,
// so the ratios printed are (a) against the target of 3 M vertices/s per core and (b)
// 2 threads against 1. Rates are given per wall-clock second and per CPU second of the process
// (the latter is meaningful on a loaded, shared machine).
//
//   ./build/bench/bench_render [--benchmark_min_time=2]   (then a short --noise 32 8 comparison)
//   ./build/bench/bench_render --noise [SIZE] [SPP] [PROFILE_PATHS] [ONLY] [PROBE] [no-table]
//     (README's: 64 16). ONLY: run the default and the variants whose name contains it (e.g.
//     bssrdf), or one of its '|'-separated parts ("" or "all": every variant); PROBE: a light
//     probe file (angular or lat-long, as hdr-render --probe; "": the built-in sky);
//     no-table: the scene without its table
//   ./build/bench/bench_render --bssrdf-target [SIZE] [SPP] [PROFILE_PATHS] [PROBE] [no-table]
//   ./build/bench/bench_render --delta-m-table [SCALE]     (δ-M and export errors on slabs)
//   ./build/bench/bench_render --zoned-table [SCALE] [D] [normal|angles]  (zoned similarity)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>
#include <unistd.h>

#include "hdr/media/export.h"
#include "hdr/media/milk.h"
#include "hdr/pipeline/light_probe.h"
#include "hdr/render/bssrdf.h"
#include "hdr/render/renderer.h"

namespace {

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

std::shared_ptr<const hdr::render::Medium> milk(bool mie) {
    hdr::media::MediumOptions mo;
    mo.phase_tables = mie;
    auto p = hdr::media::compute_milk(hdr::media::MilkParams{}, mo);
    if (!p.ok()) {
        std::fprintf(stderr, "milk: %s\n", p.error().message.c_str());
        std::abort();
    }
    auto m = hdr::render::Medium::from_properties(*p);
    if (!m.ok()) {
        std::fprintf(stderr, "milk: %s\n", m.error().message.c_str());
        std::abort();
    }
    return std::make_shared<const hdr::render::Medium>(std::move(*m));
}

// Whole milk's optical properties with its Mie phase tables, and the index of its wavelength
// nearest 550 nm: the medium of the δ-M and zoned slab tables. nullopt after printing why.
struct Milk550 {
    hdr::media::OpticalProperties props;
    size_t k = 0;
};

std::optional<Milk550> milk_near_550() {
    hdr::media::MediumOptions mo;
    mo.phase_tables = true;
    auto props = hdr::media::compute_milk(hdr::media::MilkParams{}, mo);
    if (!props.ok()) {
        std::fprintf(stderr, "milk: %s\n", props.error().message.c_str());
        return std::nullopt;
    }
    Milk550 m{std::move(*props), 0};
    for (size_t i = 0; i < m.props.wavelengths_nm.size(); ++i) {
        if (std::abs(m.props.wavelengths_nm[i] - 550) <
            std::abs(m.props.wavelengths_nm[m.k] - 550)) {
            m.k = i;
        }
    }
    return m;
}

struct Rates {
    double wall = 0, cpu = 0, depth = 0, busy = 0;  // busy: process CPU s per wall s
};

std::map<std::string, Rates> g_rates;

void run(benchmark::State& state, bool mie) {
    static auto hg_medium = milk(false);
    static auto mie_medium = milk(true);
    auto env = std::make_shared<const hdr::render::LightProbe>(hdr::render::builtin_sky());
    auto scene = hdr::render::make_builtin_scene(
        hdr::render::SceneKind::kMilkGlass, mie ? mie_medium : hg_medium, 1.345f, env, 1.0f);
    // Frame the glass tightly so that nearly every path enters the milk.
    scene.camera.eye = Eigen::Vector3f(0.0f, 45.0f, 160.0f);
    scene.camera.target = Eigen::Vector3f(0.0f, 45.0f, 0.0f);
    scene.camera.vfov_deg = 12.0f;
    hdr::render::RenderParams p;
    p.width = 32;
    p.height = 32;
    p.spp = 2;
    p.tile_size = 8;  // 16 tiles: enough to balance 2 threads
    p.threads = static_cast<int>(state.range(0));
    uint64_t vertices = 0, paths = 0;
    double wall = 0, cpu = 0;
    uint64_t seed = 1;
    for (auto _ : state) {
        p.seed = seed++;
        double c0 = cpu_seconds();
        auto r = hdr::render::render(scene, p);
        cpu += cpu_seconds() - c0;
        wall += r->report.seconds;
        vertices += r->report.vertices;
        paths += r->report.paths;
    }
    Rates& rt = g_rates[std::string(mie ? "mie" : "hg") + std::to_string(p.threads)];
    rt.wall = vertices / wall;
    rt.cpu = vertices / cpu;
    rt.depth = static_cast<double>(vertices) / paths;
    rt.busy = cpu / wall;
    state.counters["Mvert/s"] = rt.wall / 1e6;
    state.counters["Mvert/cpu-s"] = rt.cpu / 1e6;
    state.counters["mean_depth"] = rt.depth;
}

void BM_MilkGlassHg(benchmark::State& s) {
    run(s, false);
}

void BM_MilkGlassMie(benchmark::State& s) {
    run(s, true);
}

BENCHMARK(BM_MilkGlassHg)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MilkGlassMie)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// --noise [SIZE] [SPP]: the milk-glass scene as hdr-render draws it (default camera, whole
// milk with Mie tables, built-in sky) at SIZE² pixels and SPP samples, rendered twice with
// different seeds per estimator variant. Over the pixels whose centre ray hits the glass:
// relative noise of one render, sqrt(mean (Y1 − Y2)² / 2) / mean Y (luminance), chroma noise
// sqrt(mean |c1 − c2|² / 2) of the chromaticity c = (R, G) / (R + G + B), the mean Y with its
// standard error (the variants must agree), the seconds per render, and the extrapolated time
// for 512² at 2 % (and 5 %) luminance noise on two free cores: (CPU-s per render / 2) ·
// (512² / SIZE²) · (noise / target)² (noise ∝ 1/√spp, cost ∝ pixels · spp).
// Issue #14's additions, each beside the default (today's exact estimator) with its
// efficiency 1 / (noise² · CPU s) relative to the default's:
// - "noise target": RenderParams::noise_target set to the noise the default measured (equal
//   noise), cap 8× the default's spp: the samples go where the tiles are noisy;
// - "delta-M f": Medium::delta_m(f), the APPROXIMATION of hdr-render --delta-m (its error
//   is measured by --delta-m-table, not here; the mean Y printed shows its bias).
// - "bssrdf": RenderParams::bssrdf with the DiffuseProfile of the milk (hdr-render --bssrdf),
//   an APPROXIMATION whose error is the "mean Y vs default" column; the profile's own cost
//   (computed once, cached by hdr-render) is printed before the table. PROFILE_PATHS walks per
//   wavelength (default 16384, as hdr-render).
// - "glass wall": the milk in a tumbler of glass (hdr-render --glass-wall 2.5: n = 1.5, 2.5 mm
//   wall, 6 mm base, rim 15 mm above the milk), exact; another scene, so its mean Y differs
//   and "glass pixels" are those whose centre ray meets the glass. Refractive NEE acts only
//   through the free surface there (the side and bottom connections would cross the glass);
//   the "no refractive NEE" wall variant shows what that part still buys, and the default
//   against "no refractive NEE" what the whole of it buys without a wall.
// - "zoned D": RenderParams::zoned_similarity = D (hdr-render --zoned-similarity), an
//   APPROXIMATION; its slab errors are --zoned-table's, its glass error the mean-Y column.
// - "hero after k events": RenderParams::hero_after = k (exact): spectral MIS on the first k
//   scattering events, the hero wavelength alone after.
// - "depth window": RenderParams::depth_window (exact): roulette and splitting on β e^{−σ_tr z}.
// - "guided c= a= nu=": RenderParams::guiding (exact): a share c of the paths take the
//   zero-variance-based (Dwivedi) walk, whose vertices draw Dwivedi's direction with
//   probability a (else the phase function's) and the stretched distance (ν0 = nu mean free
//   paths; "auto": from the albedo), combined with the classical walk by the balance heuristic.
struct Variant {
    const char* name;
    bool refractive_nee = true, stratify = true, single = false, similarity = false;
    bool noise_target = false;
    double delta_m = 0.0;
    bool bssrdf = false;
    int64_t bssrdf_paths = 0;   // walks of its own profile (0: PROFILE_PATHS')
    int bssrdf_probes = 8;      // RenderParams::bssrdf_probes
    float wall_mm = 0.0f;       // the glass wall's thickness (0: none)
    double zoned = -1;          // zoned-similarity depth D (< 0: off)
    int64_t hero_after = -1;    // RenderParams::hero_after (< 0: off)
    bool depth_window = false;  // RenderParams::depth_window
    double guide_c = 0.0, guide_a = 0.5, guide_nu = 0.0;  // RenderParams::guiding
};

// Two renders' statistics over the glass pixels (see run_noise).
struct GlassStats {
    int pixels = 0;
    double mean_y = 0, median_rel = 0, rel = 0, chroma = 0, sum_d2 = 0;
};

GlassStats glass_stats(const hdr::render::Scene& scene,
                       const hdr::Image& im0,
                       const hdr::Image& im1) {
    const hdr::Image* im[2] = {&im0, &im1};
    const int size = im0.width();
    // Mask: pixel-centre rays that hit the glass (the camera model of render()).
    const auto& cam = scene.camera;
    Eigen::Vector3f fw = (cam.target - cam.eye).normalized();
    Eigen::Vector3f rt = fw.cross(cam.up).normalized();
    Eigen::Vector3f up = rt.cross(fw);
    float th = std::tan(cam.vfov_deg * 3.14159265f / 360.0f);
    double sum_y = 0, sum_d2 = 0, sum_c2 = 0;
    std::vector<double> rel_pixel;  // per pixel |Y1 − Y2| / (√2 mean): its median
    int n = 0;
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            float px = (x + 0.5f) / size, py = (y + 0.5f) / size;
            Eigen::Vector3f d = (fw + (2 * px - 1) * th * rt - (2 * py - 1) * th * up).normalized();
            float t0, t1;
            Eigen::Vector3f n0, n1;
            const hdr::render::Shape& glass =
                scene.body.wall ? scene.body.wall_hull() : scene.body.shape;
            if (!glass.intersect(cam.eye, d, &t0, &t1, &n0, &n1) || t0 <= 0) {
                continue;
            }
            double yy[2], c[2][2];
            for (int k = 0; k < 2; ++k) {
                double r = im[k]->at(x, y, 0), g = im[k]->at(x, y, 1), b = im[k]->at(x, y, 2);
                yy[k] = 0.2126 * r + 0.7152 * g + 0.0722 * b;
                double s = std::max(r + g + b, 1e-9);
                c[k][0] = r / s;
                c[k][1] = g / s;
            }
            sum_y += 0.5 * (yy[0] + yy[1]);
            rel_pixel.push_back(std::abs(yy[0] - yy[1]) / std::sqrt(2.0) /
                                std::max(0.5 * (yy[0] + yy[1]), 1e-9));
            sum_d2 += 0.5 * (yy[0] - yy[1]) * (yy[0] - yy[1]);
            sum_c2 += 0.5 * ((c[0][0] - c[1][0]) * (c[0][0] - c[1][0]) +
                             (c[0][1] - c[1][1]) * (c[0][1] - c[1][1]));
            ++n;
        }
    }
    GlassStats out;
    out.pixels = n;
    out.mean_y = sum_y / n;
    std::nth_element(rel_pixel.begin(), rel_pixel.begin() + n / 2, rel_pixel.end());
    // For a normal error, the median of |e| is 0.674 σ: report it as a σ equivalent.
    out.median_rel = rel_pixel[n / 2] / 0.674;
    out.rel = std::sqrt(sum_d2 / n) / out.mean_y;
    out.chroma = std::sqrt(sum_c2 / n);
    out.sum_d2 = sum_d2;
    return out;
}

// The light probe file `probe` (as hdr-render --probe reads it), or the built-in sky for "";
// nullptr (with the error on stderr) if it cannot be read.
std::shared_ptr<const hdr::render::LightProbe> environment(const std::string& probe) {
    if (probe.empty()) {
        return std::make_shared<const hdr::render::LightProbe>(hdr::render::builtin_sky());
    }
    auto read = hdr::pipeline::read_light_probe(probe);
    if (!read.ok()) {
        std::fprintf(stderr, "probe: %s\n", read.error().message.c_str());
        return nullptr;
    }
    return std::make_shared<const hdr::render::LightProbe>(std::move(*read));
}

int run_noise(int size,
              int spp,
              int64_t profile_paths,
              const std::string& only = "",
              const std::string& probe = "",
              bool table = true) {
    auto medium = milk(true);
    auto env = environment(probe);
    if (!env) {
        return 1;
    }
    auto wanted = [&](const std::string& name) {
        if (only.empty() || only == "all" || name == "default") {
            return true;
        }
        for (size_t a = 0; a <= only.size();) {
            const size_t b = std::min(only.find('|', a), only.size());
            if (b > a && name.find(only.substr(a, b - a)) != std::string::npos) {
                return true;
            }
            a = b + 1;
        }
        return false;
    };
    // Designated initialisers: every field not named keeps Variant's default (the default
    // estimator's).
    const Variant variants[] = {
        {.name = "default"},
        {.name = "no refractive NEE", .refractive_nee = false},
        {.name = "random hero", .stratify = false},
        {.name = "single wavelength", .single = true},
        {.name = "similarity (approx.)", .similarity = true},
        {.name = "noise target (= default's)", .noise_target = true},
        {.name = "delta-M f=0.5 (approx.)", .delta_m = 0.5},
        {.name = "delta-M f=0.8 (approx.)", .delta_m = 0.8},
        {.name = "bssrdf (approx.)", .bssrdf = true},
        {.name = "bssrdf, 4096-walk profile (approx.)", .bssrdf = true, .bssrdf_paths = 4096},
        {.name = "bssrdf, 1 entry point per exit (approx.)", .bssrdf = true, .bssrdf_probes = 1},
        {.name = "glass wall 2.5 mm", .wall_mm = 2.5f},
        {.name = "glass wall 2.5 mm, no refractive NEE", .refractive_nee = false, .wall_mm = 2.5f},
        {.name = "zoned D=8 (approx.)", .zoned = 8.0},
        {.name = "zoned D=4 (approx.)", .zoned = 4.0},
        {.name = "zoned D=2 (approx.)", .zoned = 2.0},
        {.name = "zoned D=1 (approx.)", .zoned = 1.0},
        {.name = "hero after 0 events", .hero_after = 0},
        {.name = "hero after 4 events", .hero_after = 4},
        {.name = "hero after 16 events", .hero_after = 16},
        {.name = "hero after 64 events", .hero_after = 64},
        {.name = "depth window", .depth_window = true},
        {.name = "depth window + hero after 16", .hero_after = 16, .depth_window = true},
        {.name = "guided c=0.5 a=0 nu=auto", .guide_c = 0.5, .guide_a = 0.0},
        {.name = "guided c=0.5 a=0 nu=30", .guide_c = 0.5, .guide_a = 0.0, .guide_nu = 30.0},
        {.name = "guided c=0.25 a=0 nu=30", .guide_c = 0.25, .guide_a = 0.0, .guide_nu = 30.0},
        {.name = "guided c=0.5 a=0 nu=10", .guide_c = 0.5, .guide_a = 0.0, .guide_nu = 10.0},
        {.name = "guided c=0.5 a=0.5 nu=auto", .guide_c = 0.5},
        {.name = "guided c=0.5 a=1 nu=auto", .guide_c = 0.5, .guide_a = 1.0},
        {.name = "guided c=0.25 a=0.1 nu=2", .guide_c = 0.25, .guide_a = 0.1, .guide_nu = 2.0},
        {.name = "guided c=0.5 a=0 nu=30 + hero after 16",
         .hero_after = 16,
         .guide_c = 0.5,
         .guide_a = 0.0,
         .guide_nu = 30.0},
    };
    auto similar = std::make_shared<const hdr::render::Medium>(medium->similarity());
    double default_noise = 0, default_efficiency = 0, default_mean = 0, default_mean_se = 0;
    double load[3] = {0, 0, 0};
    getloadavg(load, 3);
    std::printf(
        "noise: milk-glass%s, whole milk (Mie), %dx%d, %d spp, 2 renders per variant, under "
        "%s; load average %.2f at the start\n",
        table ? "" : " without its table",
        size,
        size,
        spp,
        probe.empty() ? "the built-in sky" : probe.c_str(),
        load[0]);
    hdr::render::ProfileParams pp;
    pp.paths = profile_paths;
    hdr::render::ProfileReport prep;
    const double pc0 = cpu_seconds();
    auto profile = hdr::render::DiffuseProfile::compute(*medium, 1.345f, pp, &prep);
    if (!profile.ok()) {
        std::fprintf(stderr, "profile: %s\n", profile.error().message.c_str());
        return 1;
    }
    auto shared_profile = std::make_shared<const hdr::render::DiffuseProfile>(*profile);
    std::printf(
        "  diffuse profile (BSSRDF mode): %lld walks x %zu wavelengths, %.3g events, %.1f s "
        "(%.1f CPU-s), once per medium (hdr-render caches it); %s\n",
        static_cast<long long>(profile_paths),
        profile->lambda_nm().size(),
        static_cast<double>(prep.events),
        prep.seconds,
        cpu_seconds() - pc0,
        profile->to_string().c_str());
    for (const Variant& v : variants) {
        if (!wanted(v.name)) {
            continue;
        }
        if (v.bssrdf_paths > profile_paths) {
            continue;  // the short comparison's profile is smaller than this variant's
        }
        auto used = v.similarity ? similar : medium;
        if (v.delta_m > 0) {
            used = std::make_shared<const hdr::render::Medium>(medium->delta_m(v.delta_m).value());
        }
        std::optional<hdr::render::GlassWall> wall;
        if (v.wall_mm > 0.0f) {
            wall = hdr::render::GlassWall{};
            wall->thickness = v.wall_mm;
        }
        auto scene = hdr::render::make_builtin_scene(
            hdr::render::SceneKind::kMilkGlass, used, 1.345f, env, 1.0f, wall);
        if (!table) {
            scene.floor.reset();
        }
        hdr::render::RenderParams p;
        p.width = p.height = size;
        p.spp = spp;
        if (v.noise_target) {
            p.noise_target = default_noise;
            p.spp = 8 * spp;
            p.noise_batch = std::max(2, spp / 2);
        }
        p.refractive_nee = v.refractive_nee;
        if (v.bssrdf) {
            p.bssrdf_probes = v.bssrdf_probes;
            p.bssrdf = shared_profile;
            if (v.bssrdf_paths > 0) {
                hdr::render::ProfileParams own;
                own.paths = v.bssrdf_paths;
                p.bssrdf = std::make_shared<const hdr::render::DiffuseProfile>(
                    hdr::render::DiffuseProfile::compute(*medium, 1.345f, own).value());
            }
        }
        p.stratify_wavelengths = v.stratify;
        p.single_wavelength = v.single;
        if (v.zoned >= 0) {
            p.zoned_similarity = v.zoned;
        }
        p.hero_after = v.hero_after;
        p.depth_window = v.depth_window;
        p.guiding.probability = v.guide_c;
        p.guiding.direction_probability = v.guide_a;
        p.guiding.nu0 = v.guide_nu;
        std::vector<hdr::Image> im;
        double seconds = 0, cpu = 0, depth = 0, mean_spp = 0;
        for (uint64_t seed : {1, 2}) {
            p.seed = seed;
            double c0 = cpu_seconds();
            auto r = hdr::render::render(scene, p);
            cpu += cpu_seconds() - c0;
            seconds += r->report.seconds;
            depth = r->report.mean_depth();
            mean_spp += static_cast<double>(r->report.paths) / (size * size) / 2;
            im.push_back(std::move(r->image));
        }
        const GlassStats st = glass_stats(scene, im[0], im[1]);
        const int n = st.pixels;
        const double mean_y = st.mean_y, median_rel = st.median_rel, rel = st.rel,
                     chroma = st.chroma, sum_d2 = st.sum_d2;
        // Extrapolated from CPU time (meaningful on a loaded machine) to two free cores.
        double cpu512 = cpu / 2 * (512.0 * 512.0) / (size * size) / 2.0;
        auto minutes = [&](double target) { return cpu512 * (rel / target) * (rel / target) / 60; };
        const double efficiency = 1.0 / (rel * rel * cpu / 2);
        const double mean_se = std::sqrt(sum_d2 / n / n / 2);
        if (std::string(v.name) == "default") {
            default_noise = rel;
            default_efficiency = efficiency;
            default_mean = mean_y;
            default_mean_se = mean_se;
        }
        std::printf(
            "  %-22s %6.2f s/render (%.2f CPU-s), mean depth %.0f: glass pixels %d, mean Y %.4f "
            "± %.4f, luminance noise %.3f (median pixel %.3f), chroma noise %.4f; 512²: %.0f spp "
            "for 2 %% noise, %.0f min on 2 free cores (5 %%: %.0f spp, %.0f min); mean spp "
            "%.1f, efficiency 1/(noise^2 CPU-s) %.3g = %.2fx the default's; mean Y vs the "
            "default's %+.2f %% ± %.2f %%\n",
            v.name,
            seconds / 2,
            cpu / 2,
            depth,
            n,
            mean_y,
            mean_se,
            rel,
            median_rel,
            chroma,
            mean_spp * (rel / 0.02) * (rel / 0.02),
            minutes(0.02),
            mean_spp * (rel / 0.05) * (rel / 0.05),
            minutes(0.05),
            mean_spp,
            efficiency,
            default_efficiency > 0 ? efficiency / default_efficiency : 0.0,
            100 * (mean_y / default_mean - 1),
            100 * std::hypot(mean_se, default_mean_se) / default_mean);
    }
    return 0;
}

// --bssrdf-target [SIZE] [SPP] [PROFILE_PATHS] [PROBE] [no-table]: issue #14's BSSRDF target,
// measured at the size itself (default 512², 64 spp): the milk glass as hdr-render --bssrdf
// draws it (under PROBE, else the built-in sky; "" is the sky; no-table: without the table), two
// seeds; the profile's cost (once per medium), each render's wall and CPU seconds, the noise
// over the glass pixels, and the time for 2 % (and 5 %) at this size on two free cores from the
// CPU time (noise ∝ 1/√spp); first today's estimator (RenderParams::bssrdf_probes = 8), then the
// unsplit one (1 entry point per exit point, session 4's but for its sequence's dimension order)
// at the same spp with its efficiency ratio. Its error against the exact estimator is
// run_noise's "mean Y vs the default's" (an exact render at 512² is hours).
int run_bssrdf_target(
    int size, int spp, int64_t profile_paths, const std::string& probe = "", bool table = true) {
    auto medium = milk(true);
    auto env = environment(probe);
    if (!env) {
        return 1;
    }
    double load[3] = {0, 0, 0};
    getloadavg(load, 3);
    hdr::render::ProfileParams pp;
    pp.paths = profile_paths;
    hdr::render::ProfileReport prep;
    const double pc0 = cpu_seconds();
    auto profile = hdr::render::DiffuseProfile::compute(*medium, 1.345f, pp, &prep);
    if (!profile.ok()) {
        std::fprintf(stderr, "profile: %s\n", profile.error().message.c_str());
        return 1;
    }
    std::printf(
        "bssrdf target: milk-glass%s, whole milk (Mie), %dx%d, %d spp, under %s; load "
        "average %.2f at the start\n  profile: %lld walks x %zu wavelengths, %.1f s (%.1f "
        "CPU-s)\n",
        table ? "" : " without its table",
        size,
        size,
        spp,
        probe.empty() ? "the built-in sky" : probe.c_str(),
        load[0],
        static_cast<long long>(profile_paths),
        profile->lambda_nm().size(),
        prep.seconds,
        cpu_seconds() - pc0);
    auto scene = hdr::render::make_builtin_scene(
        hdr::render::SceneKind::kMilkGlass, medium, 1.345f, env, 1.0f);
    if (!table) {
        scene.floor.reset();  // to see which light the table brings (docs/measurements.md)
    }
    hdr::render::RenderParams p;
    p.width = p.height = size;
    p.spp = spp;
    p.bssrdf = std::make_shared<const hdr::render::DiffuseProfile>(std::move(*profile));
    // Today's estimator (8 entry points per camera exit point), then beside it the unsplit one
    // of session 4 (1 entry point) at the same spp: its efficiency ratio.
    double first_efficiency = 0;
    for (int probes : {8, 1}) {
        p.bssrdf_probes = probes;
        std::vector<hdr::Image> im;
        double wall = 0, cpu = 0;
        for (uint64_t seed : {1, 2}) {
            p.seed = seed;
            const double c0 = cpu_seconds();
            auto r = hdr::render::render(scene, p);
            cpu += cpu_seconds() - c0;
            wall += r->report.seconds;
            im.push_back(std::move(r->image));
        }
        const GlassStats st = glass_stats(scene, im[0], im[1]);
        const double cpu1 = cpu / 2;
        auto minutes = [&](double target) {
            return cpu1 / 2 * (st.rel / target) * (st.rel / target) / 60;
        };
        const double efficiency = 1.0 / (st.rel * st.rel * cpu1);
        if (first_efficiency == 0) {
            first_efficiency = efficiency;
        }
        std::printf(
            "  %d entry point%s per exit point: %.1f s/render (%.1f CPU-s): glass pixels %d, mean "
            "Y %.4f, luminance noise %.4f (median pixel %.4f), chroma noise %.4f; %dx%d at 2 %% "
            "noise: %.0f spp, %.2f min on 2 free cores (target 1 min); at 5 %%: %.0f spp, %.2f "
            "min; efficiency 1/(noise^2 CPU-s) %.3g = %.2fx the first row's\n",
            probes,
            probes == 1 ? "" : "s",
            wall / 2,
            cpu1,
            st.pixels,
            st.mean_y,
            st.rel,
            st.median_rel,
            st.chroma,
            size,
            size,
            spp * (st.rel / 0.02) * (st.rel / 0.02),
            minutes(0.02),
            spp * (st.rel / 0.05) * (st.rel / 0.05),
            minutes(0.05),
            efficiency,
            efficiency / first_efficiency);
        std::fflush(stdout);
    }
    return 0;
}

// --delta-m-table [SCALE]: the error table of the δ-M approximation (hdr-render --delta-m) and
// of the exported media (mie-props --export, rendered by our own estimator with the phase
// function each target holds) against the exact estimator, on slabs with whole milk's Mie
// phase function at 550 nm and n = 1.345 (Fresnel faces), normal incidence: total R and T,
// each ± its standard error, for τ = 1, 10, 100, 1000 and albedo 0.99, 0.999, 0.9999. Paths per
// quantity: SCALE (default 1) × 200k, 100k, 40k, 20k for the four τ. Also the vertices per
// path of each, whose ratio to the exact one is the speed-up per path.
int run_delta_m_table(double scale) {
    const std::optional<Milk550> milk550 = milk_near_550();
    if (!milk550) {
        return 1;
    }
    const hdr::media::OpticalProperties* props = &milk550->props;
    const size_t k550 = milk550->k;
    // The one-wavelength medium at 550 nm, and what each export writes for it.
    hdr::media::OpticalProperties one = *props;
    auto pick = [&](auto& v) { v = {v[k550]}; };
    pick(one.wavelengths_nm);
    pick(one.sigma_s_per_mm);
    pick(one.sigma_a_per_mm);
    pick(one.sigma_t_per_mm);
    pick(one.g);
    one.phase = {props->phase[k550]};
    auto pbrt = hdr::media::prepare_export(one, hdr::media::ExportFormat::kPbrtV4);
    auto mitsuba = hdr::media::prepare_export(one, hdr::media::ExportFormat::kMitsuba3);
    auto exact = hdr::render::TabulatedPhase::from_mie(props->phase[k550]);
    if (!pbrt.ok() || !mitsuba.ok() || !exact.ok()) {
        std::fprintf(stderr, "export or phase failed\n");
        return 1;
    }
    std::vector<double> mu_reg;
    const size_t nreg = mitsuba->tabphase.size();
    for (size_t i = 0; i < nreg; ++i) {
        mu_reg.push_back(-1.0 + 2.0 * i / (nreg - 1));
    }
    auto reg = hdr::render::TabulatedPhase::from_cosines(mu_reg, mitsuba->tabphase);
    const double g = exact->mean_cosine();
    auto shared_exact = std::make_shared<const hdr::render::TabulatedPhase>(*exact);
    auto shared_reg = std::make_shared<const hdr::render::TabulatedPhase>(*reg);
    double load[3] = {0, 0, 0};
    getloadavg(load, 3);
    std::printf(
        "delta-M table: slabs of whole milk's Mie phase at %.0f nm (g = %.4f), n = 1.345, "
        "normal incidence; pbrt-v4 export HG g* = %.4f, Mitsuba 3 tabphase (%zu nodes) g* = "
        "%.4f; load average %.2f\n",
        props->wavelengths_nm[k550],
        g,
        pbrt->g,
        nreg,
        mitsuba->g,
        load[0]);

    struct Method {
        const char* name;
        double f;    // δ-M fraction, or
        int target;  // 0 exact/δ-M, 1 pbrt HG, 2 mitsuba table
    };

    const Method methods[] = {{"exact", 0.0, 0},
                              {"delta-M f=0.1", 0.1, 0},
                              {"delta-M f=0.2", 0.2, 0},
                              {"delta-M f=0.3", 0.3, 0},
                              {"delta-M f=0.5", 0.5, 0},
                              {"delta-M f=0.8", 0.8, 0},
                              {"pbrt-v4 export", 0.0, 1},
                              {"mitsuba3 export", 0.0, 2}};
    const double taus[] = {1, 10, 100, 1000};
    const double paths[] = {200000, 100000, 40000, 20000};
    for (double albedo : {0.99, 0.999, 0.9999}) {
        for (int ti = 0; ti < 4; ++ti) {
            const double tau = taus[ti];
            double r0 = 0, t0 = 0, v0 = 1;
            for (const Method& m : methods) {
                hdr::render::SlabParams sp;
                sp.n_rel = 1.345;
                sp.spp = static_cast<int64_t>(paths[ti] * scale);
                sp.seed = 11;
                sp.albedo = albedo;
                sp.tau = tau;
                if (m.target == 0) {
                    sp.phase = shared_exact;
                    sp.delta_m = m.f;
                } else {
                    // σ_s* = σ_s (1 − g)/(1 − g*) with σ_t = 1 in the exact slab.
                    const double gs = m.target == 1 ? pbrt->g : mitsuba->g;
                    const double ss = albedo * (1 - g) / (1 - gs);
                    const double st = ss + (1 - albedo);
                    sp.albedo = ss / st;
                    sp.tau = tau * st;
                    if (m.target == 1) {
                        sp.g = gs;
                    } else {
                        sp.phase = shared_reg;
                    }
                }
                const double c0 = cpu_seconds();
                auto r = hdr::render::estimate_slab(sp);
                const double cpu = cpu_seconds() - c0;
                if (!r.ok()) {
                    std::fprintf(stderr, "slab: %s\n", r.error().message.c_str());
                    return 1;
                }
                const double vpp = r->report.mean_depth();
                if (m.target == 0 && m.f == 0) {
                    r0 = r->reflectance;
                    t0 = r->transmittance;
                    v0 = vpp;
                }
                std::printf(
                    "  albedo %.4f tau %6.0f %-16s R %.5f ± %.5f (%+6.2f %%)  T %.5f ± %.5f "
                    "(%+6.2f %%)  %.0f vertices/path (%.2fx fewer), %.1f CPU-s\n",
                    albedo,
                    tau,
                    m.name,
                    r->reflectance,
                    r->reflectance_se,
                    100 * (r->reflectance / r0 - 1),
                    r->transmittance,
                    r->transmittance_se,
                    t0 > 0 ? 100 * (r->transmittance / t0 - 1) : 0.0,
                    vpp,
                    v0 / vpp,
                    cpu);
                std::fflush(stdout);
            }
        }
    }
    return 0;
}

// --zoned-table [SCALE] [D] [PART]: the error table of zoned similarity (hdr-render
// --zoned-similarity D) against the exact estimator, on the slabs of --delta-m-table (whole
// milk's Mie phase at 550 nm, n = 1.345, τ = 1, 10, 100, 1000, albedo 0.99, 0.999, 0.9999;
// SCALE × 200k, 100k, 40k, 20k paths per quantity): total R and T at normal incidence for
// D = 8, 4, 2, 1, 0.5 and 0 (plain similarity) transport mean free paths, each ± its
// standard error with the difference from the exact value in % and in standard errors of the
// difference (skipped where no point of the slab is D deep: that is the exact estimator, the
// same numbers); then, for the exact estimator and D alone, R and T at the view angles 30°, 50°,
// 70° and 80° (by reciprocity the radiance leaving the slab at that angle under a uniform sky
// of radiance 1). PART "normal" or "angles" runs only that half, "thick" only the τ = 100,
// albedo 0.99 slab at D (SCALE × 40k paths). The vertices per path give the speed-up per
// path; the CPU seconds are printed beside each.
int run_zoned_table(double scale, double d_angles, const std::string& part) {
    const std::optional<Milk550> milk550 = milk_near_550();
    if (!milk550) {
        return 1;
    }
    const hdr::media::OpticalProperties* props = &milk550->props;
    const size_t k550 = milk550->k;
    auto exact = hdr::render::TabulatedPhase::from_mie(props->phase[k550]);
    if (!exact.ok()) {
        std::fprintf(stderr, "phase: %s\n", exact.error().message.c_str());
        return 1;
    }
    auto phase = std::make_shared<const hdr::render::TabulatedPhase>(*exact);
    double load[3] = {0, 0, 0};
    getloadavg(load, 3);
    std::printf(
        "zoned-similarity table: slabs of whole milk's Mie phase at %.0f nm (g = %.4f), n = "
        "1.345; D in transport mean free paths 1/(sigma_s (1 - g) + sigma_a); load average "
        "%.2f\n",
        props->wavelengths_nm[k550],
        exact->mean_cosine(),
        load[0]);
    const double taus[] = {1, 10, 100, 1000};
    const double paths[] = {200000, 100000, 40000, 20000};
    const double ds[] = {8, 4, 2, 1, 0.5, 0};
    auto slab = [&](double albedo, int ti, double view, std::optional<double> d, double* cpu) {
        hdr::render::SlabParams sp;
        sp.n_rel = 1.345;
        sp.spp = std::max<int64_t>(1000, static_cast<int64_t>(paths[ti] * scale));
        sp.seed = 11;
        sp.albedo = albedo;
        sp.tau = taus[ti];
        sp.view_deg = view;
        sp.phase = phase;
        sp.zoned_similarity = d;
        const double c0 = cpu_seconds();
        auto r = hdr::render::estimate_slab(sp);
        *cpu = cpu_seconds() - c0;
        if (!r.ok()) {
            std::fprintf(stderr, "slab: %s\n", r.error().message.c_str());
            std::exit(1);
        }
        return *r;
    };
    auto line = [](double albedo,
                   double tau,
                   double view,
                   const std::string& name,
                   const hdr::render::SlabResult& r,
                   const hdr::render::SlabResult& r0,
                   double cpu,
                   double cpu0) {
        auto diff = [](double v, double se, double v0, double se0) {
            char buf[64];
            const double s = std::hypot(se, se0);
            std::snprintf(buf,
                          sizeof buf,
                          "(%+6.2f %%, %+5.1f SE)",
                          v0 > 0 ? 100 * (v / v0 - 1) : 0.0,
                          s > 0 ? (v - v0) / s : 0.0);
            return std::string(buf);
        };
        std::printf(
            "  albedo %.4f tau %5.0f view %2.0f %-10s R %.5f ± %.5f %s  T %.5f ± %.5f %s  %.0f "
            "vertices/path (%.2fx fewer), %.1f CPU-s (%.2fx less)\n",
            albedo,
            tau,
            view,
            name.c_str(),
            r.reflectance,
            r.reflectance_se,
            diff(r.reflectance, r.reflectance_se, r0.reflectance, r0.reflectance_se).c_str(),
            r.transmittance,
            r.transmittance_se,
            diff(r.transmittance, r.transmittance_se, r0.transmittance, r0.transmittance_se)
                .c_str(),
            r.report.mean_depth(),
            r0.report.mean_depth() / r.report.mean_depth(),
            cpu,
            cpu0 / std::max(cpu, 1e-9));
        std::fflush(stdout);
    };
    char dname[32];
    if (part == "thick") {
        // The slab whose T decides the default D: τ = 100, albedo 0.99 (reduced albedo 0.89,
        // where similarity theory errs most), normal incidence, exact and D.
        double cpu0 = 0;
        const hdr::render::SlabResult r0 = slab(0.99, 2, 0, std::nullopt, &cpu0);
        line(0.99, 100, 0, "exact", r0, r0, cpu0, cpu0);
        double cpu = 0;
        const hdr::render::SlabResult r = slab(0.99, 2, 0, d_angles, &cpu);
        std::snprintf(dname, sizeof dname, "D=%g", d_angles);
        line(0.99, 100, 0, dname, r, r0, cpu, cpu0);
        return 0;
    }
    for (double albedo : {0.99, 0.999, 0.9999}) {
        for (int ti = 0; ti < 4 && (part == "all" || part == "normal"); ++ti) {
            double cpu0 = 0;
            const hdr::render::SlabResult r0 = slab(albedo, ti, 0, std::nullopt, &cpu0);
            line(albedo, taus[ti], 0, "exact", r0, r0, cpu0, cpu0);
            for (double d : ds) {
                // No point at depth D ℓ* (half the slab is less): the exact estimator itself,
                // the same numbers (tests/render/zoned_test.cpp); not run again.
                const double ell = 1.0 / (albedo * (1.0 - exact->mean_cosine()) + 1.0 - albedo);
                if (d * ell >= taus[ti] / 2) {
                    continue;
                }
                double cpu = 0;
                const hdr::render::SlabResult r = slab(albedo, ti, 0, d, &cpu);
                std::snprintf(dname, sizeof dname, "D=%g", d);
                line(albedo, taus[ti], 0, dname, r, r0, cpu, cpu0);
            }
        }
    }
    std::snprintf(dname, sizeof dname, "D=%g", d_angles);
    for (double albedo : {0.99, 0.999, 0.9999}) {
        for (int ti = 0; ti < 4 && (part == "all" || part == "angles"); ++ti) {
            for (double view : {30.0, 50.0, 70.0, 80.0}) {
                double cpu0 = 0, cpu = 0;
                const double ell = 1.0 / (albedo * (1.0 - exact->mean_cosine()) + 1.0 - albedo);
                if (d_angles * ell >= taus[ti] / 2) {
                    continue;  // no deep zone: the exact estimator
                }
                const hdr::render::SlabResult r0 = slab(albedo, ti, view, std::nullopt, &cpu0);
                const hdr::render::SlabResult r = slab(albedo, ti, view, d_angles, &cpu);
                line(albedo, taus[ti], view, dname, r, r0, cpu, cpu0);
            }
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (argc >= 2 && std::string(argv[1]) == "--delta-m-table") {
        return run_delta_m_table(argc >= 3 ? std::atof(argv[2]) : 1.0);
    }
    if (argc >= 2 && std::string(argv[1]) == "--zoned-table") {
        return run_zoned_table(argc >= 3 ? std::atof(argv[2]) : 1.0,
                               argc >= 4 ? std::atof(argv[3]) : 2.0,
                               argc >= 5 ? argv[4] : "all");
    }
    if (argc >= 2 && std::string(argv[1]) == "--bssrdf-target") {
        return run_bssrdf_target(argc >= 3 ? std::atoi(argv[2]) : 512,
                                 argc >= 4 ? std::atoi(argv[3]) : 64,
                                 argc >= 5 ? std::atoll(argv[4]) : 16384,
                                 argc >= 6 ? argv[5] : "",
                                 !(argc >= 7 && std::string(argv[6]) == "no-table"));
    }
    if (argc >= 2 && std::string(argv[1]) == "--noise") {
        return run_noise(argc >= 3 ? std::atoi(argv[2]) : 64,
                         argc >= 4 ? std::atoi(argv[3]) : 16,
                         argc >= 5 ? std::atoll(argv[4]) : 16384,
                         argc >= 6 ? argv[5] : "",
                         argc >= 7 ? argv[6] : "",
                         !(argc >= 8 && std::string(argv[7]) == "no-table"));
    }
    benchmark::RunSpecifiedBenchmarks();
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) > 0) {
        std::printf(
            "load average %.2f %.2f %.2f on %ld CPUs (the other processes' share of the "
            "cores shows as 2-thread busy < 2)\n",
            load[0],
            load[1],
            load[2],
            sysconf(_SC_NPROCESSORS_ONLN));
    }
    for (const char* k : {"hg", "mie"}) {
        const Rates& one = g_rates[std::string(k) + "1"];
        const Rates& two = g_rates[std::string(k) + "2"];
        std::printf(
            "%s phase: 1 thread %.2f M vertices/s (%.2f per CPU-s, %.2fx the 3 M/s target), "
            "mean depth %.0f; 2 threads %.2f M vertices/s: scaling 2T/1T = %.2f (wall), "
            "per-CPU-s ratio %.2f, CPUs busy %.2f\n",
            k,
            one.wall / 1e6,
            one.cpu / 1e6,
            one.cpu / 3e6,
            one.depth,
            two.wall / 1e6,
            two.wall / one.wall,
            two.cpu / one.cpu,
            two.busy);
    }
    // Issue #14's variants beside the default estimator, from this same run, kept short
    // (32², 8 spp: ~1 CPU-s per render, noise figures ±10 %); `--noise 64 16` for the README's.
    std::printf("short comparison (the documented figures: bench_render --noise 64 16):\n");
    return run_noise(32, 8, 1024);
}
