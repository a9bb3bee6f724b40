// SPDX-License-Identifier: MIT
// estimate_slab (hdr/render/renderer.h): reflectance and transmittance of a slab by the path
// tracer of render(), for comparison with exact radiative-transfer tables.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <new>
#include <numbers>
#include <vector>

#include <tbb/parallel_for.h>

#include "hdr/core/rng.h"
#include "hdr/render/renderer.h"

#include "core/parallel_impl.h"
#include "guiding_impl.h"
#include "path_tracer_impl.h"

namespace hdr::render {
namespace {

using Context = detail::TraceContext;
using detail::splitmix64;
using Vec3 = Eigen::Vector3f;

// The slab of `p` (the layer −τ <= y <= 0, laterally infinite) under the sky: radiance 1 over
// the upper hemisphere, 0 below (a lat-long map whose rows split exactly at the horizon).
Scene slab_scene(const SlabParams& p) {
    Image sky(64, 32, 3, 0.0f);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 64; ++x) {
            for (int c = 0; c < 3; ++c) {
                sky.at(x, y, c) = 1.0f;
            }
        }
    }
    Scene scene;
    scene.environment = std::make_shared<LightProbe>(
        std::move(LightProbe::create(sky, ProbeMapping::kLatLong, "sky")).value());
    scene.body.ior = static_cast<float>(p.n_rel);
    Medium medium = Medium::grey(
        static_cast<float>(p.albedo), static_cast<float>(1.0 - p.albedo), static_cast<float>(p.g));
    if (p.phase) {  // validate() checked that these build
        medium = std::move(Medium::create_tabulated({550.0f},
                                                    {static_cast<float>(p.albedo)},
                                                    {static_cast<float>(1.0 - p.albedo)},
                                                    {*p.phase}))
                     .value();
        if (p.delta_m > 0) {
            medium = std::move(medium.delta_m(p.delta_m)).value();
        }
    }
    scene.body.medium = std::make_shared<Medium>(p.similarity ? medium.similarity() : medium);
    scene.body.shape.kind = ShapeKind::kSlab;
    scene.body.shape.center = Vec3(0.0f, static_cast<float>(-p.tau / 2), 0.0f);
    scene.body.shape.half_extent = Vec3(1.0f, static_cast<float>(p.tau / 2), 1.0f);
    return scene;
}

Context slab_context(const Scene& scene, const SlabParams& p) {
    Context ctx;
    ctx.scene = &scene;
    ctx.medium = scene.body.medium.get();
    ctx.env = scene.environment.get();
    ctx.matched = p.n_rel == 1.0;
    ctx.flat_spectrum = true;
    ctx.eps = 1e-6f * static_cast<float>(std::max(1.0, p.tau));
    if (p.zoned_similarity) {
        detail::set_zoned_similarity(&ctx, *p.zoned_similarity);
    }
    ctx.guide_probability = static_cast<float>(p.guiding.probability);
    ctx.guide_nu0 = static_cast<float>(p.guiding.nu0);
    ctx.guide_direction_probability = static_cast<float>(p.guiding.direction_probability);
    return ctx;
}

// The mean radiance (over wavelengths) seen at one face of the slab and its standard error.
struct FaceEstimate {
    double mean = 0.0;
    double se = 0.0;
    uint64_t vertices = 0;
};

// Side 0 (R): looking down at the top face from the sky side; side 1 (T): looking up at the
// bottom face. p.spp paths in chunks of 4096, path i drawing from Rng(hash(seed, side), i),
// so the estimate does not depend on the thread count.
// `progress` (optional) gets the fraction of both faces' paths done: this face is `side` of
// the two.
FaceEstimate estimate_face(
    const Context& ctx, const SlabParams& p, int side, int threads, const ProgressFn& progress) {
    const float th = static_cast<float>(p.view_deg * std::numbers::pi / 180.0);
    constexpr int64_t kChunk = 4096;
    const int64_t chunks = (p.spp + kChunk - 1) / kChunk;
    Vec3 dir = side == 0 ? Vec3(std::sin(th), -std::cos(th), 0.0f)
                         : Vec3(std::sin(th), std::cos(th), 0.0f);
    Vec3 face = side == 0 ? Vec3::Zero() : Vec3(0.0f, static_cast<float>(-p.tau), 0.0f);
    Vec3 origin = face - dir;
    std::vector<double> sum(chunks, 0.0), sum2(chunks, 0.0);
    std::vector<uint64_t> verts(chunks, 0);
    // Progress from whichever worker gets the lock (never concurrently with itself).
    std::atomic<int64_t> chunks_done{0};
    std::mutex progress_mutex;
    hdr::detail::run_in_arena(threads, [&] {
        tbb::parallel_for(int64_t{0}, chunks, [&](int64_t k) {
            for (int64_t i = k * kChunk; i < std::min(p.spp, (k + 1) * kChunk); ++i) {
                Rng rng(splitmix64(p.seed * 2 + side), static_cast<uint64_t>(i));
                SampledSpectrum lambdas = sample_wavelengths(rng.uniform_float());
                double v = detail::trace_path(ctx, lambdas, origin, dir, rng, &verts[k]).mean();
                sum[k] += v;
                sum2[k] += v * v;
            }
            const int64_t done = chunks_done.fetch_add(1) + 1;
            if (progress) {
                std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
                if (lock.owns_lock()) {
                    progress((side + static_cast<double>(done) / chunks) / 2.0);
                }
            }
        });
    });
    FaceEstimate out;
    double s = 0, s2 = 0;
    for (int64_t k = 0; k < chunks; ++k) {
        s += sum[k];
        s2 += sum2[k];
        out.vertices += verts[k];
    }
    double n = static_cast<double>(p.spp);
    out.mean = s / n;
    double var = n > 1 ? std::max(0.0, (s2 - n * out.mean * out.mean) / (n - 1)) : 0.0;
    out.se = std::sqrt(var / n);
    return out;
}

}  // namespace

Result<void> SlabParams::validate() const {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "slab", what);
    };
    if (!(albedo >= 0.0 && albedo <= 1.0))
        return bad("albedo must be in [0, 1]");
    if (!(tau > 0.0) || !std::isfinite(tau))
        return bad("optical thickness tau must be > 0");
    if (!(std::abs(g) < 1.0))
        return bad("g must be in (-1, 1)");
    if (!(n_rel > 0.0) || !std::isfinite(n_rel))
        return bad("n-rel must be > 0");
    if (!(view_deg >= 0.0 && view_deg < 90.0))
        return bad("view angle must be in [0, 90) degrees");
    if (spp < 1)
        return bad("spp must be >= 1");
    if (threads < 0)
        return bad("threads must be >= 0");
    if (delta_m != 0.0 && !phase)
        return bad("delta-M truncation needs a tabulated phase function");
    if (!(delta_m >= 0.0 && delta_m <= 0.99))
        return bad("delta-M fraction must be in [0, 0.99]");
    if (zoned_similarity && !(*zoned_similarity >= 0.0))
        return bad("zoned-similarity depth must be >= 0 transport mean free paths");
    if (zoned_similarity && (similarity || delta_m != 0.0))
        return bad("zoned similarity is neither combined with plain similarity nor delta-M");
    HDR_RETURN_IF_ERROR(detail::check_guiding(guiding, "slab"));
    if (guiding.probability > 0.0 && zoned_similarity)
        return bad("guiding applies to the exact walk: not with zoned similarity");
    return {};
}

Result<SlabResult> estimate_slab(const SlabParams& p, const ProgressFn& progress) {
    HDR_RETURN_IF_ERROR(p.validate());
    const Scene scene = slab_scene(p);
    const Context ctx = slab_context(scene, p);
    const int threads = hdr::detail::resolve_threads(p.threads);
    SlabResult out;
    auto start = std::chrono::steady_clock::now();
    FaceEstimate r, t;
    try {
        r = estimate_face(ctx, p, 0, threads, progress);
        t = estimate_face(ctx, p, 1, threads, progress);
    } catch (const std::bad_alloc&) {
        // Two doubles and a count per chunk of 4096 paths: only an absurd spp gets here.
        return make_error(ErrorCode::kInvalidArgument,
                          "slab",
                          "cannot allocate the sums for " + std::to_string(p.spp) + " paths");
    }
    if (progress) {
        progress(1.0);
    }
    out.reflectance = r.mean;
    out.reflectance_se = r.se;
    out.transmittance = t.mean;
    out.transmittance_se = t.se;
    out.report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.report.paths = 2 * static_cast<uint64_t>(p.spp);
    out.report.vertices = r.vertices + t.vertices;
    out.report.threads = threads;
    return out;
}

}  // namespace hdr::render
