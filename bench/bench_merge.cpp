// SPDX-License-Identifier: MIT
// Merging 5 exposures of 12 megapixels: hdr::merge::merge_exposures vs OpenCV's MergeDebevec
// on the same frames with the same response, one run each, printing the ratio.
//
//   ./build/bench/bench_merge [width height]      (default 4000 3000)
//
// The frames are synthetic (a smooth scene plus a seeded texture through a gamma response),
// so the benchmark needs no data files; OpenCV gets them as 8-bit BGR cv::Mats, we get them as
// CodeImages (converting is not timed for either).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>

#include "hdr/core/rng.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/refine.h"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    const int width = argc > 2 ? std::atoi(argv[1]) : 4000;
    const int height = argc > 2 ? std::atoi(argv[2]) : 3000;
    const int frames = 5;
    const double gamma = 2.2;

    // The response both sides use: g(z) = ln((z/255)^gamma), z = 0 mapped to 0.5.
    hdr::response::ResponseCurve curve;
    cv::Mat cv_response(256, 1, CV_32FC3);
    for (int z = 0; z < 256; ++z) {
        const double e = std::pow(std::max(z, 1) / 255.0 * (z == 0 ? 0.5 : 1.0), gamma);
        for (int c = 0; c < 3; ++c) {
            curve.g[static_cast<size_t>(c)].push_back(std::log(e));
        }
        cv_response.at<cv::Vec3f>(z) =
            cv::Vec3f(static_cast<float>(e), static_cast<float>(e), static_cast<float>(e));
    }

    std::vector<double> times;
    std::vector<float> cv_times;
    std::vector<hdr::CodeImage> ours(frames);
    std::vector<cv::Mat> mats;
    for (int k = 0; k < frames; ++k) {
        times.push_back(std::ldexp(1.0, 2 * k - 4));  // 1/16 .. 16 s, two stops apart
        cv_times.push_back(static_cast<float>(times.back()));
        ours[static_cast<size_t>(k)] = {width, height, 3, 8, {}};
        ours[static_cast<size_t>(k)].data.resize(static_cast<size_t>(width) * height * 3);
        mats.emplace_back(height, width, CV_8UC3);
    }
    hdr::Rng rng(42);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            // Radiance over ~12 stops left to right, with a texture of +-30%.
            const double base = std::exp2(12.0 * x / width - 8.0) * (1.0 + 0.5 * y / height);
            for (int c = 0; c < 3; ++c) {
                const double radiance = base * (0.7 + 0.6 * rng.uniform_float()) * (1.0 - 0.2 * c);
                for (int k = 0; k < frames; ++k) {
                    const double v = std::min(1.0, radiance * times[static_cast<size_t>(k)]);
                    const auto code =
                        static_cast<uint16_t>(std::lround(255.0 * std::pow(v, 1.0 / gamma)));
                    const size_t i = (static_cast<size_t>(y) * width + x) * 3 + c;
                    ours[static_cast<size_t>(k)].data[i] = code;
                    mats[static_cast<size_t>(k)]
                        .data[(static_cast<size_t>(y) * width + x) * 3 + (2 - c)] =
                        static_cast<uint8_t>(code);
                }
            }
        }
    }

    std::printf("bench_merge: %d frames of %dx%d (%.1f MP), %d threads available\n",
                frames,
                width,
                height,
                width * static_cast<double>(height) / 1e6,
                cv::getNumThreads());

    auto t0 = std::chrono::steady_clock::now();
    auto result = hdr::merge::merge_exposures(ours, times, curve);
    const double t_ours = seconds_since(t0);
    if (!result.ok()) {
        std::fprintf(stderr, "merge failed: %s\n", result.error().message.c_str());
        return 1;
    }
    benchmark::DoNotOptimize(result->radiance.data().data());

    hdr::merge::MergeParams log_params;
    log_params.mean = hdr::merge::MergeMean::kLog;
    log_params.weight_by_exposure = false;  // OpenCV's estimator: equal frame weights
    t0 = std::chrono::steady_clock::now();
    auto result_log = hdr::merge::merge_exposures(ours, times, curve, log_params);
    const double t_ours_log = seconds_since(t0);
    benchmark::DoNotOptimize(result_log->radiance.data().data());

    cv::Mat cv_hdr;
    t0 = std::chrono::steady_clock::now();
    cv::createMergeDebevec()->process(mats, cv_hdr, cv_times, cv_response);
    const double t_cv = seconds_since(t0);
    benchmark::DoNotOptimize(cv_hdr.data);

    // Sanity: the log-domain merge with equal frame weights is OpenCV's estimator (its weights
    // are the hat plus one, averaged over the channels),
    // where the middle frame is well exposed (elsewhere our clipped/black rules differ).
    double max_log_diff = 0;
    for (int y = 0; y < height; y += 7) {
        for (int x = 0; x < width; x += 7) {
            const cv::Vec3f v = cv_hdr.at<cv::Vec3f>(y, x);
            for (int c = 0; c < 3; ++c) {
                const int mid = ours[2].data[(static_cast<size_t>(y) * width + x) * 3 + c];
                if (mid < 16 || mid > 240) {
                    continue;
                }
                const double a = result_log->radiance.at(x, y, c);
                if (a > 0 && v[2 - c] > 0) {
                    max_log_diff = std::max(max_log_diff, std::abs(std::log(a / v[2 - c])));
                }
            }
        }
    }

    // The refinement that merge_stack and hdr-merge run after recovery (refine.h): its cost
    // beside one merge, on the default point sample of about a million pixels.
    t0 = std::chrono::steady_clock::now();
    auto refined = hdr::merge::refine_response(ours, times, curve);
    const double t_refine = seconds_since(t0);
    if (!refined.ok()) {
        std::fprintf(stderr, "refine failed: %s\n", refined.error().message.c_str());
        return 1;
    }

    std::printf("  hdr::merge (arithmetic mean): %8.3f s\n", t_ours);
    std::printf("  hdr::merge (log mean, equal frame weights): %8.3f s\n", t_ours_log);
    std::printf("  cv::MergeDebevec:             %8.3f s\n", t_cv);
    std::printf("  ratio OpenCV / ours: %.1fx (arithmetic), %.1fx (log)\n",
                t_cv / t_ours,
                t_cv / t_ours_log);
    std::printf(
        "  max |ln(ours_log / OpenCV)|, well-exposed 1/49 subsample: %.3f (weights differ by +1)\n",
        max_log_diff);
    std::printf("  response refinement (refine_response, default): %.3f s (%s)\n",
                t_refine,
                refined->report.to_string().c_str());
    std::printf("  ratio OpenCV merge / (our refinement + merge): %.1fx\n",
                t_cv / (t_refine + t_ours));
    return 0;
}
