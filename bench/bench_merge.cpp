// SPDX-License-Identifier: MIT
// Merging exposures: hdr::merge::merge_exposures against OpenCV's MergeDebevec, and the
// held-out score of our default pipeline against OpenCV's on the four real stacks.
//
//   ./build/bench/bench_merge [WIDTH HEIGHT] [--reps R]   speed (default 4000 3000, 5 frames)
//   ./build/bench/bench_merge --held-out [--downscale D]  held-out score (default full size)
//   ./build/bench/bench_merge --held-out --variants [--downscale D]  ours with one default
//       changed at a time, beside OpenCV (default: each stack at the HeldOut CTest's size)
//   ./build/bench/bench_merge --smoke                     both, tiny, for the CTest
//   ./build/bench/bench_merge --whole [--rounds R]        whole processes, 5 x 12 MP JPEG -> .exr
//
// Speed: 5 synthetic frames (a smooth scene plus a seeded texture through a gamma response,
// so no data files are needed), the same response for both; OpenCV gets them as 8-bit BGR
// cv::Mats, we get CodeImages (converting is not timed for either). Each row is the median of R
// runs (default 5) after a warm-up, wall and process CPU time (all threads); ours runs with all
// threads and with one (MergeParams::threads = 1), so the ratio against OpenCV is not just our
// thread count (OpenCV parallelises parts of MergeDebevec over cv::getNumThreads() threads:
// its CPU time says how much).
//
// Whole merge (issue #17): the hdr-merge process at its defaults against an OpenCV process
// (this executable with --opencv-peer: imread, CalibrateDebevec, MergeDebevec, imwrite .exr) on
// the Nikon D90 stack (5 x 12.2 MP JPEG, exposure values from EXIF), alternating, medians of R
// rounds (default 3), wall and the child's user + system CPU; then our stages' shares, the same
// library calls in this process, and the other lossless EXR compressions of the write stage.
//
// Held-out score (tests/support/held_out.h): for each interior frame of Memorial, the Canon S45,
// St. Louis Arch (aligned) and the Nikon D90 stacks (../shared/data/stacks), the pipeline merges
// the other frames, recovering its response without the held-out one, and the map is
// re-exposed at the held-out frame's exposure value through that response; the RMS code-value
// error over the photograph's unclipped pixels is reported per frame and pooled. Ours is the
// default pipeline (merge_frames: Debevec-Malik, refinement, merge); OpenCV's is
// CalibrateDebevec + MergeDebevec at their defaults, on the same frames and exposure values.
// --variants prints the pooled score per stack for ours at its defaults, without refinement,
// with equal frame weights (MergeParams::weight_by_exposure off) and with frame weights by
// photon exposure t/N² instead of t·ISO/N² (the EXIF ISO divided out: what the photon-noise
// argument of weight_by_exposure asks for when the ISO varies, as on the Nikon), and OpenCV:
// what the score depends on (docs/measurements.md #15).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/photo.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hdr/core/rng.h"
#include "hdr/io/exif.h"
#include "hdr/io/image_io.h"
#include "hdr/io/stack_file.h"
#include "hdr/merge/align.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/refine.h"
#include "hdr/merge/stack.h"
#include "hdr/pipeline/stack.h"

#include "support/held_out.h"

namespace {

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
    double wall = 0.0;  ///< median over the runs, seconds
    double cpu = 0.0;   ///< process CPU time (all threads) of that run
};

/// A warm-up run (unless `warm_up` is false), then `reps` runs; the one with the median wall.
Timing median_run(int reps, bool warm_up, const std::function<void()>& fn) {
    if (warm_up) {
        fn();
    }
    std::vector<Timing> runs;
    for (int r = 0; r < reps; ++r) {
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        fn();
        runs.push_back(
            {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
             cpu_seconds() - c0});
    }
    std::sort(
        runs.begin(), runs.end(), [](const Timing& a, const Timing& b) { return a.wall < b.wall; });
    return runs[runs.size() / 2];
}

int run_speed(int width, int height, int reps, bool warm_up) {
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

    std::printf(
        "bench_merge: %d frames of %dx%d (%.1f MP); median of %d runs%s; "
        "OpenCV threads %d\n",
        frames,
        width,
        height,
        width * static_cast<double>(height) / 1e6,
        reps,
        warm_up ? " after a warm-up" : "",
        cv::getNumThreads());

    hdr::merge::MergeParams one_thread;
    one_thread.threads = 1;
    hdr::merge::MergeParams log_params;
    log_params.mean = hdr::merge::MergeMean::kLog;
    log_params.weight_by_exposure = false;  // OpenCV's estimator: equal frame weights
    hdr::merge::MergeParams log_one = log_params;
    log_one.threads = 1;
    hdr::Image result_log;
    auto merge = [&](const hdr::merge::MergeParams& p, hdr::Image* keep) {
        auto r = hdr::merge::merge_exposures(ours, times, curve, p);
        if (!r.ok()) {
            std::fprintf(stderr, "merge failed: %s\n", r.error().message.c_str());
            std::exit(1);
        }
        benchmark::DoNotOptimize(r->radiance.data().data());
        if (keep != nullptr) {
            *keep = std::move(r->radiance);
        }
    };
    const Timing t_ours = median_run(reps, warm_up, [&] { merge({}, nullptr); });
    const Timing t_ours1 = median_run(reps, warm_up, [&] { merge(one_thread, nullptr); });
    const Timing t_log = median_run(reps, warm_up, [&] { merge(log_params, &result_log); });
    const Timing t_log1 = median_run(reps, warm_up, [&] { merge(log_one, nullptr); });
    cv::Mat cv_hdr;
    const Timing t_cv = median_run(reps, warm_up, [&] {
        cv::createMergeDebevec()->process(mats, cv_hdr, cv_times, cv_response);
        benchmark::DoNotOptimize(cv_hdr.data);
    });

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
                const double a = result_log.at(x, y, c);
                if (a > 0 && v[2 - c] > 0) {
                    max_log_diff = std::max(max_log_diff, std::abs(std::log(a / v[2 - c])));
                }
            }
        }
    }

    // The refinement that merge_frames and hdr-merge run after recovery (refine.h): its cost
    // beside one merge, on the default point sample of about a million pixels.
    hdr::merge::RefineReport refine_report;
    const Timing t_refine = median_run(reps, false, [&] {
        auto refined = hdr::merge::refine_response(ours, times, curve);
        if (!refined.ok()) {
            std::fprintf(stderr, "refine failed: %s\n", refined.error().message.c_str());
            std::exit(1);
        }
        refine_report = refined->report;
    });

    auto row = [](const char* name, const Timing& t) {
        std::printf("  %-46s wall %8.3f s   cpu %8.3f s\n", name, t.wall, t.cpu);
    };
    row("hdr::merge (arithmetic mean), all threads", t_ours);
    row("hdr::merge (arithmetic mean), 1 thread", t_ours1);
    row("hdr::merge (log mean, equal weights), all threads", t_log);
    row("hdr::merge (log mean, equal weights), 1 thread", t_log1);
    row("cv::MergeDebevec", t_cv);
    std::printf(
        "  ratio OpenCV / ours (wall): %.1fx arithmetic, %.1fx log; one thread: %.1fx, "
        "%.1fx\n",
        t_cv.wall / t_ours.wall,
        t_cv.wall / t_log.wall,
        t_cv.wall / t_ours1.wall,
        t_cv.wall / t_log1.wall);
    std::printf(
        "  max |ln(ours_log / OpenCV)|, well-exposed 1/49 subsample: %.3f (weights differ by +1)\n",
        max_log_diff);
    row("response refinement (refine_response, default)", t_refine);
    std::printf("    %s\n", refine_report.to_string().c_str());
    std::printf("  ratio OpenCV merge / (our refinement + merge) (wall): %.1fx\n",
                t_cv.wall / (t_refine.wall + t_ours.wall));
    return 0;
}

int run_held_out(int downscale, const std::vector<size_t>& which) {
    const std::string stacks = std::string(HDR_SHARED_DATA_DIR) + "/stacks";  // CMake
    std::printf(
        "held-out score: RMS code-value error predicting each interior frame from a "
        "merge of the others%s\n",
        downscale > 1 ? (" (frames at 1/" + std::to_string(downscale) + " size)").c_str()
                      : " (full resolution)");
    std::printf(
        "  %-16s %-32s %10s %10s %9s\n", "stack", "held-out frame", "ours", "OpenCV", "samples");
    for (size_t i : which) {
        const hdr::test::RealStackSpec& spec = hdr::test::real_stacks()[i];
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        auto stack = hdr::test::load_real_stack(stacks, spec, downscale);
        if (!stack.ok()) {
            std::fprintf(stderr, "%s\n", stack.error().to_string().c_str());
            return 2;
        }
        auto ours = hdr::test::held_out_score(*stack, hdr::test::ours_default_pipeline);
        auto theirs = hdr::test::held_out_score(*stack, hdr::test::opencv_default_pipeline);
        if (!ours.ok() || !theirs.ok()) {
            std::fprintf(stderr,
                         "%s: %s\n",
                         spec.name,
                         (ours.ok() ? theirs.error() : ours.error()).to_string().c_str());
            return 3;
        }
        for (size_t k = 0; k < ours->frames.size(); ++k) {
            std::printf("  %-16s %-32s %10.2f %10.2f %9zu\n",
                        spec.name,
                        spec.files[ours->frames[k].frame],
                        ours->frames[k].rms,
                        theirs->frames[k].rms,
                        ours->frames[k].samples);
        }
        std::printf("  %-16s %-32s %10.2f %10.2f   (%dx%d, %zu frames; %.0f s wall, %.0f s cpu)\n",
                    spec.name,
                    "pooled",
                    ours->rms,
                    theirs->rms,
                    stack->frames[0].width,
                    stack->frames[0].height,
                    stack->frames.size(),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    cpu_seconds() - c0);
        std::fflush(stdout);
    }
    return 0;
}

// ---- #17 "The whole merge fast": whole processes, 5 x 12 MP JPEG -> .exr ----------------

/// One child process: wall seconds (fork to reap) and its CPU seconds (user + system, all its
/// threads, from wait4). Exits the benchmark if the child fails.
Timing run_child(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) {
        argv.push_back(const_cast<char*>(a.c_str()));
    }
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
        execv(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    rusage ru{};
    wait4(pid, &status, 0, &ru);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::fprintf(stderr, "%s failed (status %d)\n", args[0].c_str(), status);
        std::exit(1);
    }
    auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
    return {wall, sec(ru.ru_utime) + sec(ru.ru_stime)};
}

/// The peer as a script would run it (bench_merge --opencv-peer OUT T1,T2,.. FILES...):
/// cv::imread each frame, CalibrateDebevec and MergeDebevec at their defaults, imwrite .exr
/// (ZIP, OpenCV's default; half, as our file for this stack).
int run_opencv_peer(int argc, char** argv, int first) {
    if (argc - first < 4) {
        std::fprintf(stderr, "--opencv-peer OUT T1,T2,... FILES...\n");
        return 1;
    }
    const std::string out = argv[first];
    std::vector<float> times;
    for (const char* p = argv[first + 1]; *p != '\0';) {
        char* end = nullptr;
        times.push_back(std::strtof(p, &end));
        p = *end == ',' ? end + 1 : end;
    }
    std::vector<cv::Mat> mats;
    for (int i = first + 2; i < argc; ++i) {
        mats.push_back(cv::imread(argv[i], cv::IMREAD_COLOR));
        if (mats.back().empty()) {
            std::fprintf(stderr, "%s: cannot read\n", argv[i]);
            return 2;
        }
    }
    if (mats.size() != times.size()) {
        std::fprintf(stderr, "%zu times for %zu frames\n", times.size(), mats.size());
        return 1;
    }
    cv::Mat response;
    cv::Mat hdr;
    cv::createCalibrateDebevec()->process(mats, response, times);
    cv::createMergeDebevec()->process(mats, hdr, times, response);
    const std::vector<int> flags = {cv::IMWRITE_EXR_TYPE, cv::IMWRITE_EXR_TYPE_HALF};
    return cv::imwrite(out, hdr, flags) ? 0 : 2;
}

/// Our process's stages, in this process, with the calls hdr-merge makes (its defaults):
/// decode (io::read_stack_frames), the alignment check and the preparation of the fit (the
/// part of merge_frames before its first progress report), response recovery (sampling +
/// solve: "calibrating"), refinement, merging, and the EXR write. Each stage's wall and CPU
/// (process CPU time, all threads) is taken at the first progress report of the next stage.
struct Stages {
    std::vector<std::string> names;
    std::vector<Timing> t;
    size_t extra = 0;  ///< trailing rows that are not stages of the run (alternatives)
};

Stages our_stages(const std::vector<std::string>& files,
                  const std::vector<double>& exposures,
                  const std::string& out) {
    Stages s;
    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpu_seconds();
    auto mark = [&](const std::string& name) {
        const auto t1 = std::chrono::steady_clock::now();
        const double c1 = cpu_seconds();
        s.names.push_back(name);
        s.t.push_back({std::chrono::duration<double>(t1 - t0).count(), c1 - c0});
        t0 = t1;
        c0 = c1;
    };
    // As pipeline::merge_stack: the frames as bytes (io::read_stack_frames), read in place.
    auto frames = hdr::io::read_stack_frames(files);
    if (!frames.ok()) {
        std::fprintf(stderr, "%s\n", frames.error().to_string().c_str());
        std::exit(2);
    }
    std::vector<hdr::CodeView> views;
    for (const hdr::CodeFrame& f : *frames) {
        views.push_back(f.view());
    }
    mark("decode (5 JPEG, parallel)");
    hdr::pipeline::StackParams sp;
    sp.merge.weighting = sp.debevec.weighting;
    std::mutex m;
    std::string stage = "alignment check + fit frames";
    auto r = hdr::merge::merge_frames(
        std::span<const hdr::CodeView>(views), exposures, sp, [&](std::string_view st, double) {
            std::lock_guard<std::mutex> lock(m);
            if (st != stage) {
                mark(stage);
                stage = std::string(st);
            }
        });
    if (!r.ok()) {
        std::fprintf(stderr, "%s\n", r.error().to_string().c_str());
        std::exit(3);
    }
    mark(stage);
    hdr::io::WriteReport report;
    hdr::io::WriteOptions piz;  // hdr-merge's EXR compression
    piz.exr_compression = hdr::io::ExrCompression::kPiz;
    if (auto w = hdr::io::write_image(out, r->merged.radiance, piz, &report); !w.ok()) {
        std::fprintf(stderr, "%s\n", w.error().to_string().c_str());
        std::exit(2);
    }
    mark("write .exr (PIZ, " + std::to_string(std::filesystem::file_size(out) / 1000000) + " MB)");
    // The other lossless choices, the same map (not in the sum): ZIP (the library's default,
    // and hdr-merge's before #17), ZIPS, RLE.
    for (const auto c : {hdr::io::ExrCompression::kZip,
                         hdr::io::ExrCompression::kZips,
                         hdr::io::ExrCompression::kRle}) {
        hdr::io::WriteOptions wo;
        wo.exr_compression = c;
        const std::string alt = out + "." + hdr::io::to_string(c) + ".exr";
        if (auto w = hdr::io::write_image(alt, r->merged.radiance, wo, &report); !w.ok()) {
            std::exit(2);
        }
        mark(std::string("(write .exr ") + hdr::io::to_string(c) + ", " +
             std::to_string(std::filesystem::file_size(alt) / 1000000) + " MB)");
        std::filesystem::remove(alt);
    }
    s.extra = 3;
    return s;
}

/// The full-resolution misalignment check alone (align_frames with the translation model), on
/// frames decoded outside the timing: what merge_frames' check cost before it was settled on a
/// coarse level first (it still runs it when the coarse level finds a shift or an untrusted pair;
/// on this tripod stack it does not).
Timing align_check(const std::vector<std::string>& files, const std::vector<double>& exposures) {
    auto frames = hdr::io::read_stack_images(files);
    if (!frames.ok()) {
        std::exit(2);
    }
    hdr::merge::AlignParams ap;
    ap.model = hdr::merge::AlignModel::kTranslation;
    Timing t;
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    auto r = hdr::merge::align_frames(*frames, exposures, ap);
    t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.cpu = cpu_seconds() - c0;
    if (!r.ok()) {
        std::exit(3);
    }
    return t;
}

int run_whole(int rounds) {
    const std::string dir = std::string(HDR_SHARED_DATA_DIR) + "/stacks/nikon_d90_night/";
    std::vector<std::string> files;
    for (const char* f : {"0011.JPG", "0012.JPG", "0013.JPG", "0014.JPG", "0015.JPG"}) {
        files.push_back(dir + f);
    }
    auto info = hdr::pipeline::frames_from_exif(files);
    if (!info.ok()) {
        std::fprintf(stderr, "%s\n", info.error().to_string().c_str());
        return 2;
    }
    std::string times;
    for (double e : info->exposures) {
        char b[32];
        std::snprintf(b, sizeof b, "%s%.9g", times.empty() ? "" : ",", e);
        times += b;
    }
    const std::filesystem::path tmp =
        std::filesystem::temp_directory_path() / ("bench_merge_whole_" + std::to_string(getpid()));
    std::filesystem::create_directories(tmp);
    const std::string ours_out = (tmp / "ours.exr").string();
    const std::string cv_out = (tmp / "opencv.exr").string();
    std::vector<std::string> ours = {HDR_MERGE_EXE};
    ours.insert(ours.end(), files.begin(), files.end());
    ours.insert(ours.end(), {"-o", ours_out, "--quiet"});
    std::vector<std::string> peer = {"/proc/self/exe", "--opencv-peer", cv_out, times};
    peer[0] = std::filesystem::read_symlink("/proc/self/exe").string();
    peer.insert(peer.end(), files.begin(), files.end());

    double load[3] = {0, 0, 0};
    getloadavg(load, 3);
    std::printf(
        "whole merge: 5 x %dx%d JPEG (Nikon D90 stack, exposures from EXIF: %s) -> .exr; "
        "%d alternating rounds, medians; load average %.1f\n",
        4288,
        2848,
        times.c_str(),
        rounds,
        load[0]);
    std::vector<Timing> t_ours;
    std::vector<Timing> t_cv;
    std::vector<Stages> stages;
    std::vector<Timing> align;
    for (int r = 0; r < rounds; ++r) {
        t_ours.push_back(run_child(ours));
        t_cv.push_back(run_child(peer));
        stages.push_back(our_stages(files, info->exposures, (tmp / "stages.exr").string()));
        align.push_back(align_check(files, info->exposures));
        std::fflush(stdout);
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    auto med = [&](const std::vector<Timing>& v) {
        std::vector<double> w, c;
        for (const Timing& t : v) {
            w.push_back(t.wall);
            c.push_back(t.cpu);
        }
        return Timing{median(w), median(c)};
    };
    const Timing o = med(t_ours);
    const Timing c = med(t_cv);
    std::printf("  %-58s wall %7.2f s   cpu %7.2f s\n",
                "hdr-merge FILES -o out.exr (process)",
                o.wall,
                o.cpu);
    std::printf("  %-58s wall %7.2f s   cpu %7.2f s\n",
                "OpenCV imread + CalibrateDebevec + MergeDebevec + imwrite",
                c.wall,
                c.cpu);
    std::printf("  whole-process ratio OpenCV / ours: wall %.2fx, cpu %.2fx\n",
                c.wall / o.wall,
                c.cpu / o.cpu);
    std::printf("  our stages in this process (same calls as hdr-merge), median per stage:\n");
    double total_w = 0, total_c = 0;
    std::vector<Timing> per;
    for (size_t k = 0; k < stages[0].names.size(); ++k) {
        std::vector<Timing> v;
        for (const Stages& s : stages) {
            if (k < s.t.size()) {
                v.push_back(s.t[k]);
            }
        }
        per.push_back(med(v));
        if (k + stages[0].extra < stages[0].names.size()) {
            total_w += per.back().wall;
            total_c += per.back().cpu;
        }
    }
    const size_t run_rows = per.size() - stages[0].extra;
    for (size_t k = 0; k < run_rows; ++k) {
        std::printf("    %-40s wall %6.2f s (%4.1f%%)   cpu %6.2f s (%4.1f%%)\n",
                    stages[0].names[k].c_str(),
                    per[k].wall,
                    100 * per[k].wall / total_w,
                    per[k].cpu,
                    100 * per[k].cpu / total_c);
    }
    std::printf("    %-40s wall %6.2f s           cpu %6.2f s\n", "sum", total_w, total_c);
    for (size_t k = run_rows; k < per.size(); ++k) {
        std::printf("    instead %-32s wall %6.2f s           cpu %6.2f s\n",
                    stages[0].names[k].c_str(),
                    per[k].wall,
                    per[k].cpu);
    }
    const Timing a = med(align);
    std::printf(
        "    not run here: the full-resolution alignment check (align_frames, translation), which "
        "the coarse level settles for this stack: wall %.2f s, cpu %.2f s\n",
        a.wall,
        a.cpu);
    std::printf("  output sizes: ours (PIZ) %.1f MB, OpenCV (ZIP) %.1f MB\n",
                std::filesystem::file_size(ours_out) / 1e6,
                std::filesystem::file_size(cv_out) / 1e6);
    std::filesystem::remove_all(tmp);
    return 0;
}

/// Ours (merge_frames) with `p` instead of the defaults.
hdr::test::Pipeline ours_with(const hdr::merge::StackMergeParams& p) {
    return [p](const std::vector<hdr::CodeImage>& frames,
               const std::vector<double>& exposures) -> hdr::Result<hdr::test::PipelineOutput> {
        HDR_ASSIGN_OR_RETURN(hdr::merge::StackMergeResult r,
                             hdr::merge::merge_frames(frames, exposures, p));
        return hdr::test::PipelineOutput{std::move(r.merged.radiance), std::move(r.curve)};
    };
}

/// Ours with each frame's exposure weight Δt_k/max Δt multiplied by min ISO / ISO_k (through
/// MergeParams::frame_weights, in the merge and in the refinement's merges), so the weight is
/// the frame's photon exposure t/N² relative to the others'. `iso` maps each exposure value of
/// the stack to its frame's EXIF ISO (every frame of a stack has a distinct exposure value).
hdr::test::Pipeline ours_photon_weights(std::vector<std::pair<double, double>> iso) {
    return [iso](const std::vector<hdr::CodeImage>& frames,
                 const std::vector<double>& exposures) -> hdr::Result<hdr::test::PipelineOutput> {
        std::vector<double> f_iso;
        double iso_min = std::numeric_limits<double>::infinity();
        for (double e : exposures) {
            const auto it = std::find_if(
                iso.begin(), iso.end(), [e](const auto& entry) { return entry.first == e; });
            f_iso.push_back(it == iso.end() ? 1.0 : it->second);
            iso_min = std::min(iso_min, f_iso.back());
        }
        hdr::merge::StackMergeParams p;
        for (size_t k = 0; k < frames.size(); ++k) {
            hdr::Image w(frames[k].width, frames[k].height, 1);
            std::fill(w.data().begin(), w.data().end(), static_cast<float>(iso_min / f_iso[k]));
            p.merge.frame_weights.push_back(std::move(w));
        }
        return ours_with(p)(frames, exposures);
    };
}

/// `downscale` 0: each stack at the size of the HeldOut CTest (1/2, 1/2, 1/4, 1/4).
int run_held_out_variants(int downscale) {
    const std::string stacks = std::string(HDR_SHARED_DATA_DIR) + "/stacks";  // CMake
    std::printf(
        "held-out score, pooled over the interior frames, ours with one default changed%s\n",
        downscale == 0  ? " (frames at the HeldOut test's sizes)"
        : downscale > 1 ? (" (frames at 1/" + std::to_string(downscale) + " size)").c_str()
                        : " (full resolution)");
    std::printf("  %-16s %9s %10s %10s %10s %9s\n",
                "stack",
                "defaults",
                "no refine",
                "equal w",
                "photon w",
                "OpenCV");
    const int test_sizes[] = {2, 2, 4, 4};
    for (size_t i = 0; i < hdr::test::real_stacks().size(); ++i) {
        const hdr::test::RealStackSpec& spec = hdr::test::real_stacks()[i];
        auto stack = hdr::test::load_real_stack(
            stacks, spec, downscale == 0 ? test_sizes[i % 4] : downscale);
        if (!stack.ok()) {
            std::fprintf(stderr, "%s\n", stack.error().to_string().c_str());
            return 2;
        }
        std::vector<std::pair<double, double>> iso;
        for (size_t k = 0; k < spec.files.size(); ++k) {
            const std::string path = stacks + "/" + spec.name + "/" + spec.files[k];
            auto info = hdr::io::read_exposure_info(path);
            iso.emplace_back(spec.exposures[k], info.ok() && info->iso ? *info->iso : 1.0);
        }
        hdr::merge::StackMergeParams no_refine;
        no_refine.refine = false;
        hdr::merge::StackMergeParams equal;
        equal.merge.weight_by_exposure = false;
        const hdr::test::Pipeline pipelines[] = {hdr::test::ours_default_pipeline,
                                                 ours_with(no_refine),
                                                 ours_with(equal),
                                                 ours_photon_weights(iso),
                                                 hdr::test::opencv_default_pipeline};
        std::printf("  %-16s", spec.name);
        for (const hdr::test::Pipeline& pipeline : pipelines) {
            auto score = hdr::test::held_out_score(*stack, pipeline);
            if (!score.ok()) {
                std::fprintf(stderr, "%s: %s\n", spec.name, score.error().to_string().c_str());
                return 3;
            }
            std::printf(" %10.2f", score->rms);
            std::fflush(stdout);
        }
        std::printf("\n");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    int width = 4000;
    int height = 3000;
    int reps = 5;
    int downscale = 1;
    bool held_out = false;
    bool variants = false;
    bool downscale_given = false;
    bool smoke = false;
    bool whole = false;
    int rounds = 3;
    std::vector<int> size;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--opencv-peer") {
            return run_opencv_peer(argc, argv, i + 1);
        }
        if (a == "--whole") {
            whole = true;
        } else if (i + 1 < argc && a == "--rounds") {
            rounds = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--smoke") {
            smoke = true;
        } else if (a == "--held-out") {
            held_out = true;
        } else if (a == "--variants") {
            variants = true;
        } else if (i + 1 < argc && a == "--reps") {
            reps = std::max(1, std::atoi(argv[++i]));
        } else if (i + 1 < argc && a == "--downscale") {
            downscale = std::max(1, std::atoi(argv[++i]));
            downscale_given = true;
        } else if (!a.empty() && a[0] != '-') {
            size.push_back(std::atoi(a.c_str()));
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 1;
        }
    }
    if (size.size() == 2) {
        width = size[0];
        height = size[1];
    }
    if (smoke) {
        // Both paths on tiny inputs: a 200x150 merge once, and the held-out score of the
        // Nikon stack (two interior frames) at 1/16 size.
        const int rc = run_speed(200, 150, 1, false);
        return rc != 0 ? rc : run_held_out(16, {3});
    }
    if (whole) {
        return run_whole(rounds);
    }
    if (held_out) {
        return variants ? run_held_out_variants(downscale_given ? downscale : 0)
                        : run_held_out(downscale, {0, 1, 2, 3});
    }
    return run_speed(width, height, reps, true);
}
