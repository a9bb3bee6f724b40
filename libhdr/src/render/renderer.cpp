// SPDX-License-Identifier: MIT
#include "hdr/render/renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <new>
#include <numbers>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hdr/core/format.h"
#include "hdr/core/rng.h"

#include "core/parallel_impl.h"
#include "guiding_impl.h"
#include "path_tracer_impl.h"
#include "sampler_impl.h"

namespace hdr::render {
namespace {

using Context = detail::TraceContext;
using detail::splitmix64;
using Vec3 = Eigen::Vector3f;
constexpr int kN = kPathWavelengths;
constexpr float kPi = std::numbers::pi_v<float>;

float scene_epsilon(const Scene& s) {
    const Shape& sh = s.body.shape;
    float scale = sh.kind == ShapeKind::kSphere ? sh.radius : sh.half_extent.minCoeff();
    if (sh.kind == ShapeKind::kCylinder) {
        scale = std::min(scale, sh.radius);
    }
    return 1e-5f * scale;
}

Context render_context(const Scene& scene, const RenderParams& params) {
    Context ctx;
    ctx.scene = &scene;
    ctx.medium = scene.body.medium.get();
    ctx.env = scene.environment.get();
    ctx.env_scale = scene.environment_scale;
    ctx.matched = scene.body.ior == 1.0f && !scene.body.wall;
    ctx.max_depth = params.max_depth;
    ctx.eps = scene_epsilon(scene);
    ctx.refractive_nee = params.refractive_nee;
    ctx.bssrdf = params.bssrdf.get();
    ctx.bssrdf_probes = params.bssrdf_probes;
    if (params.zoned_similarity) {
        detail::set_zoned_similarity(&ctx, *params.zoned_similarity);
    }
    ctx.hero_after = params.hero_after;
    ctx.depth_window = params.depth_window;
    ctx.guide_probability = static_cast<float>(params.guiding.probability);
    ctx.guide_nu0 = static_cast<float>(params.guiding.nu0);
    ctx.guide_direction_probability = static_cast<float>(params.guiding.direction_probability);
    return ctx;
}

// The pinhole camera's rays for a w × h image.
class CameraRays {
public:
    CameraRays(const Camera& cam, int w, int h)
        : eye_(cam.eye),
          forward_((cam.target - cam.eye).normalized()),
          right_(forward_.cross(cam.up).normalized()),
          up_(right_.cross(forward_)),
          tan_half_(std::tan(cam.vfov_deg * kPi / 360.0f)),
          aspect_(static_cast<float>(w) / h) {}

    const Vec3& eye() const { return eye_; }

    // The direction through image point (px, py) in [0, 1]², y down.
    Vec3 direction(float px, float py) const {
        return (forward_ + (2.0f * px - 1.0f) * tan_half_ * aspect_ * right_ -
                (2.0f * py - 1.0f) * tan_half_ * up_)
            .normalized();
    }

private:
    Vec3 eye_, forward_, right_, up_;
    float tan_half_, aspect_;
};

// One sample's wavelengths: the hero and its companions, the hero's selection pdf, and the
// selection-pdf ratios that start the path-pdf ratios.
struct SampleWavelengths {
    SampledSpectrum lambdas;
    float hero_pdf = 0.0f;
    SampledSpectrum r_init;
};

// Hero wavelengths stratified over the pixel's samples: the golden-ratio (Kronecker)
// sequence rotated by a per-pixel random offset (Cranley–Patterson), so each sample is still
// uniform and any run of consecutive sample indices covers λ evenly. In dense chromatic media
// the spectral MIS weight concentrates on the hero (the λ path pdfs diverge over hundreds of
// events), so this is what keeps the colour noise down.
SampleWavelengths sample_wavelengths_for(const RenderParams& params,
                                         double lambda_offset,
                                         uint64_t index,
                                         Rng& rng) {
    double u_lambda = lambda_offset + 0.6180339887498949 * static_cast<double>(index);
    u_lambda -= std::floor(u_lambda);
    if (!params.stratify_wavelengths) {
        u_lambda = rng.uniform_double();
    }
    const float hero = sample_wavelength_pdf(static_cast<float>(u_lambda));
    SampleWavelengths out;
    out.lambdas =
        sample_wavelengths(std::min((hero - kLambdaMin) / (kLambdaMax - kLambdaMin), 0.99999994f));
    if (params.single_wavelength) {
        out.lambdas = SampledSpectrum::Constant(out.lambdas[0]);
    }
    out.hero_pdf = wavelength_pdf(out.lambdas[0]);
    for (int i = 0; i < kN; ++i) {
        out.r_init[i] = wavelength_pdf(out.lambdas[i]) / out.hero_pdf;
    }
    return out;
}

// The running sums of one pixel's samples: RGB, their squares, and the squared luminance
// (for the variance of the pixel's mean and the tile's error estimate).
struct PixelSums {
    double sum[3] = {0, 0, 0};
    double sq[3] = {0, 0, 0};
    double lum_sq = 0;
};

constexpr double kLum[3] = {0.2126, 0.7152, 0.0722};  // Rec.709 luminance

// Adds samples first_sample + first .. + first + count − 1 of pixel (x, y) to `acc`, sample s
// drawing from Rng(hash(seed, x, y), s) whatever the thread, tile or batch.
void add_pixel_samples(const Context& ctx,
                       const CameraRays& cam,
                       const RenderParams& params,
                       int x,
                       int y,
                       int first,
                       int count,
                       PixelSums& acc,
                       uint64_t* vertices) {
    const int w = params.width;
    const int h = params.height;
    uint64_t pixel_seed = splitmix64(params.seed ^ splitmix64(static_cast<uint64_t>(y) * w + x));
    const double lambda_offset = static_cast<double>(splitmix64(pixel_seed) >> 11) * 0x1p-53;
    const int probes = ctx.bssrdf != nullptr ? ctx.bssrdf_probes : 0;
    std::vector<float> strata(static_cast<size_t>(probes) * detail::kBssrdfStrata);
    const detail::BssrdfSequence sequence(pixel_seed);
    for (int s = first; s < first + count; ++s) {
        const uint64_t index = static_cast<uint64_t>(params.first_sample + s);
        Rng rng(pixel_seed, index);
        const SampleWavelengths wl = sample_wavelengths_for(params, lambda_offset, index, rng);
        float px = (x + rng.uniform_float()) / w;
        float py = (y + rng.uniform_float()) / h;
        if (probes > 0) {
            sequence.fill(index, probes, strata.data());
        }
        SampledSpectrum l = detail::trace_path(ctx,
                                               wl.lambdas,
                                               cam.eye(),
                                               cam.direction(px, py),
                                               rng,
                                               vertices,
                                               wl.r_init,
                                               true,
                                               probes > 0 ? strata.data() : nullptr);
        auto rgb = spectrum_to_rgb(l, wl.lambdas, wl.hero_pdf);
        double lum = 0;
        for (int c = 0; c < 3; ++c) {
            acc.sum[c] += rgb[c];
            acc.sq[c] += static_cast<double>(rgb[c]) * rgb[c];
            lum += kLum[c] * rgb[c];
        }
        acc.lum_sq += lum * lum;
    }
}

// The unbiased sample variance of n values from their sum and sum of squares (0 for n < 2).
double sample_variance(double sum, double sq, int n) {
    return n < 2 ? 0.0 : std::max(0.0, (sq - sum * sum / n) / (n - 1));
}

// The tile's estimated relative error after n samples per pixel (renderer.h):
// sqrt(mean_p s²_p / n) / mean_p Ȳ_p; 0 for a black, noiseless tile, infinite for n < 2.
double tile_error(const std::vector<PixelSums>& sums, int n) {
    if (n < 2) {
        return std::numeric_limits<double>::infinity();
    }
    double var = 0, mean = 0;
    for (const PixelSums& p : sums) {
        const double lum = kLum[0] * p.sum[0] + kLum[1] * p.sum[1] + kLum[2] * p.sum[2];
        var += sample_variance(lum, p.lum_sq, n) / n;
        mean += lum / n;
    }
    var /= sums.size();
    mean /= sums.size();
    if (mean <= 0) {
        return var > 0 ? std::numeric_limits<double>::infinity() : 0.0;
    }
    return std::sqrt(var) / mean;
}

// What rendering one tile gives beside its pixels.
struct TileOutcome {
    int samples = 0;
    double error = 0;
    uint64_t vertices = 0;
    uint64_t paths = 0;
};

// Samples per pixel between two looks at the cancel flag.
constexpr int kCancelChunk = 64;

// Tile `tile` of the row-major grid of tile_size² tiles, `tiles_x` across: batches of samples
// over all its pixels (one batch of spp without a noise target) until the noise target or the
// cap. Returns false, with the tile unfinished, when `cancel` is set before a row or a chunk
// of a pixel's samples.

bool render_tile(const Context& ctx,
                 const CameraRays& cam,
                 const RenderParams& params,
                 int tile,
                 int tiles_x,
                 const std::atomic<bool>* cancel,
                 RenderResult& out,
                 TileOutcome* outcome) {
    const int ts = params.tile_size;
    const int x0 = (tile % tiles_x) * ts;
    const int y0 = (tile / tiles_x) * ts;
    const int x1 = std::min(x0 + ts, params.width);
    const int y1 = std::min(y0 + ts, params.height);
    const int nx = x1 - x0;
    std::vector<PixelSums> sums(static_cast<size_t>(nx) * (y1 - y0));
    const bool targeted = params.noise_target > 0;
    const int batch = targeted ? params.noise_batch : params.spp;
    int n = 0;
    while (n < params.spp) {
        const int k = std::min(batch, params.spp - n);
        for (int y = y0; y < y1; ++y) {
            if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
                return false;
            }
            for (int x = x0; x < x1; ++x) {
                // In chunks, so that a cancel is seen within one chunk of one pixel even at
                // 10⁵ spp (a row was seconds there); sample s draws from its own index, so
                // the sums are the same however they are chunked.
                for (int c = 0; c < k; c += kCancelChunk) {
                    if (c > 0 && cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
                        return false;
                    }
                    add_pixel_samples(ctx,
                                      cam,
                                      params,
                                      x,
                                      y,
                                      n + c,
                                      std::min(kCancelChunk, k - c),
                                      sums[static_cast<size_t>(y - y0) * nx + (x - x0)],
                                      &outcome->vertices);
                }
            }
        }
        n += k;
        outcome->paths += static_cast<uint64_t>(k) * sums.size();
        if (targeted && tile_error(sums, n) <= params.noise_target) {
            break;
        }
    }
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            const PixelSums& p = sums[static_cast<size_t>(y - y0) * nx + (x - x0)];
            for (int c = 0; c < 3; ++c) {
                out.image.at(x, y, c) = static_cast<float>(p.sum[c] / n);
                if (params.variance) {
                    out.variance.at(x, y, c) =
                        static_cast<float>(sample_variance(p.sum[c], p.sq[c], n) / n);
                }
            }
        }
    }
    outcome->samples = n;
    outcome->error = n >= 2 ? tile_error(sums, n) : 0.0;
    return true;
}

}  // namespace

uint64_t RenderParams::estimated_bytes() const {
    const uint64_t w = width > 0 ? static_cast<uint64_t>(width) : 0;
    const uint64_t h = height > 0 ? static_cast<uint64_t>(height) : 0;
    return w * h * 3 * sizeof(float) * (variance ? 2 : 1);
}

Result<void> RenderParams::validate() const {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "render", what);
    };
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    if (width < 1 || height < 1) {
        return bad("image size must be at least 1x1, got " + size);
    }
    if (width > kMaxRenderSide || height > kMaxRenderSide) {
        return bad("image size " + size + " is too large (" + format_bytes(estimated_bytes()) +
                   " of float RGB); at most " + std::to_string(kMaxRenderSide) + " per side");
    }
    if (spp < 1) {
        return bad("samples per pixel must be >= 1, got " + std::to_string(spp));
    }
    if (first_sample < 0 || tile_size < 1 || threads < 0 || max_depth < 0) {
        return bad("first sample, tile size, threads and max depth must be >= 0 (tile >= 1)");
    }
    const int64_t tiles = static_cast<int64_t>((width + tile_size - 1) / tile_size) *
                          ((height + tile_size - 1) / tile_size);
    if (tiles > std::numeric_limits<int>::max()) {
        return bad("tile size " + std::to_string(tile_size) + " gives too many tiles for " + size);
    }
    if (scene_label.find('\n') != std::string::npos) {
        return bad("the scene label must be one line");
    }
    if (!(noise_target >= 0.0 && noise_target < 1.0)) {
        return bad("noise target must lie in [0, 1) (0: off), got " + format_number(noise_target));
    }
    if (bssrdf_probes < 1) {
        return bad("BSSRDF entry points per exit point must be >= 1, got " +
                   std::to_string(bssrdf_probes));
    }
    if (noise_batch < 2) {
        return bad("noise batch must be >= 2 samples per pixel, got " +
                   std::to_string(noise_batch));
    }
    if (variance && spp < 2) {
        return bad("a variance estimate needs at least 2 samples per pixel");
    }
    if (zoned_similarity && !(*zoned_similarity >= 0.0)) {
        return bad("zoned-similarity depth must be >= 0 transport mean free paths, got " +
                   format_number(*zoned_similarity));
    }
    HDR_RETURN_IF_ERROR(detail::check_guiding(guiding, "render"));
    if (guiding.probability > 0.0 && (bssrdf || zoned_similarity)) {
        return bad(
            "guiding applies to the exact walk: not with the BSSRDF mode or zoned similarity");
    }
    if (zoned_similarity && bssrdf) {
        return bad(
            "zoned similarity and the BSSRDF mode are two different models of the "
            "interior: choose one");
    }
    return {};
}

Result<void> check_profile_matches(const DiffuseProfile& profile, const Body& body) {
    if (body.wall) {
        // The profile is of one medium/air boundary; behind glass light crosses two more
        // interfaces, is carried sideways in the wall by total internal reflection, and the
        // medium's own boundary is glass/medium: not the model the profile was computed for.
        return make_error(ErrorCode::kInvalidArgument,
                          "render",
                          "the BSSRDF mode does not model a glass wall (its diffuse profile is "
                          "of a medium/air boundary): render a walled body with the exact "
                          "estimator");
    }
    if (profile.ior() != body.ior || profile.lambda_nm() != body.medium->lambda_nm()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "render",
                          "the diffuse profile (ior " + format_number(profile.ior()) + ", " +
                              std::to_string(profile.lambda_nm().size()) +
                              " wavelengths) is not of the body's medium (ior " +
                              format_number(body.ior) + ", " + std::to_string(body.medium->size()) +
                              " wavelengths)");
    }
    return {};
}

std::string RenderReport::to_string() const {
    std::ostringstream os;
    os << paths << " paths, " << vertices << " vertices (mean depth " << mean_depth() << "), "
       << seconds << " s, " << vertices_per_second() / 1e6 << " M vertices/s on " << threads
       << " threads" << (cancelled ? " (cancelled)" : "");
    return os.str();
}

Result<RenderResult> render(const Scene& scene,
                            const RenderParams& params,
                            const ProgressFn& progress,
                            const std::atomic<bool>* cancel) {
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(scene.validate());
    if (params.bssrdf) {
        HDR_RETURN_IF_ERROR(check_profile_matches(*params.bssrdf, scene.body));
    }
    const Context ctx = render_context(scene, params);
    const CameraRays cam(scene.camera, params.width, params.height);

    RenderResult result;
    try {
        result.image = Image(params.width, params.height, 3);
        if (params.variance) {
            result.variance = Image(params.width, params.height, 3);
        }
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kInvalidArgument,
                          "render",
                          "cannot allocate the " + std::to_string(params.width) + "x" +
                              std::to_string(params.height) + " image (" +
                              format_bytes(params.estimated_bytes()) + ")");
    }
    const int ts = params.tile_size;
    const int tiles_x = (params.width + ts - 1) / ts;
    const int tiles_y = (params.height + ts - 1) / ts;
    const int tiles = tiles_x * tiles_y;
    result.tile_samples.assign(tiles, 0);
    result.tile_errors.assign(tiles, 0.0);
    std::atomic<uint64_t> vertices{0};
    std::atomic<uint64_t> paths{0};
    std::atomic<bool> stopped{false};
    std::mutex progress_mutex;
    int tiles_done = 0;
    const int threads = hdr::detail::resolve_threads(params.threads);
    auto start = std::chrono::steady_clock::now();

    hdr::detail::run_in_arena(threads, [&] {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& range) {
                for (int tile = range.begin(); tile != range.end(); ++tile) {
                    TileOutcome t;
                    if (!render_tile(ctx, cam, params, tile, tiles_x, cancel, result, &t)) {
                        stopped = true;
                        return;
                    }
                    vertices += t.vertices;
                    paths += t.paths;
                    result.tile_samples[tile] = t.samples;
                    result.tile_errors[tile] = t.error;
                    if (progress) {
                        std::lock_guard<std::mutex> lock(progress_mutex);
                        ++tiles_done;
                        progress(static_cast<double>(tiles_done) / tiles);
                    }
                }
            });
    });
    result.report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.report.vertices = vertices;
    result.report.paths = paths;
    result.report.threads = threads;
    result.report.cancelled = stopped;
    set_sample_count(result.image.metadata(), params.spp);
    set_render_provenance(result.image.metadata(),
                          {params.scene_label, {{params.seed, params.first_sample, params.spp}}});
    if (params.noise_target > 0 && !stopped) {
        const auto [lo, hi] =
            std::minmax_element(result.tile_samples.begin(), result.tile_samples.end());
        Metadata& m = result.image.metadata();
        m.add(kMetaHeaderLine, "NOISE_TARGET=" + format_number(params.noise_target));
        m.add(kMetaHeaderLine,
              "SAMPLES_PER_PIXEL=" + std::to_string(*lo) + ".." + std::to_string(*hi));
    }
    return result;
}

}  // namespace hdr::render
