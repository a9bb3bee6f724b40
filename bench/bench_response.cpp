// SPDX-License-Identifier: MIT
// Camera response recovery: our Debevec–Malik solver (Ceres, Schur-eliminated ln E) against
// OpenCV 4.6's cv::createCalibrateDebevec (dense SVD of the whole system, single precision) on
// the same frames, in one process: time (wall and CPU, median of several runs after a warm-up,
// ours with all threads and with one) and accuracy against a known response.
//
//   ./build/bench/bench_response [--frames-dir DIR] [--opencv-max N] [--reps R] [--cv-reps R]
//                                [--smoke]
//
// Timing: three frames of the Memorial Church set (memorial0064/66/68.png, 4 s, 1 s, 1/4 s,
// 512x768) from ../shared/data/stacks/memorial beside the checkout, or --frames-dir, at 70, 1000
// and 5000 samples. OpenCV's `samples` picks a grid of about that many points; we pass the same
// count to our selection. Both times include sample selection. OpenCV solves the channels one
// after another on one thread, so the one-thread row of ours is the like-for-like ratio; the
// all-threads row adds our parallel channels and Ceres threads. OpenCV's cost grows as the cube
// of the sample count (an (N·P + 257) × (N + 256) SVD per channel), so by default it runs up to
// 1000 samples (--cv-reps runs above 70) and the 5000 row prints a lower bound instead; pass
// --opencv-max 5000 to run it.
//
// Accuracy: a synthetic 6-frame, 2-stop stack (tests/support/synthetic_stack.h, seed 2) made
// from Desk.exr (../shared/data/hdr, area-downscaled to 200 px across: a scene the defaults were
// not tuned on), so the true response is known. Worst-channel RMS of g over z = 5..250 after
// removing the free constant, for ours at its defaults (1000 samples, λ = 30) and OpenCV at its
// defaults (70 samples, λ = 10) and at our sample count (1000, λ = 10).
//
// --smoke: one repetition, no warm-up, 70 samples only, a 64 px accuracy stack: seconds, for
// the CTest that keeps the benchmark building and running (bench/CMakeLists.txt).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "hdr/core/code_image.h"
#include "hdr/io/image_io.h"
#include "hdr/response/debevec.h"

#include "support/cv_codes.h"
#include "support/synthetic_stack.h"

namespace {

using Clock = std::chrono::steady_clock;

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
    double wall = 0.0;  ///< median over the runs, seconds
    double cpu = 0.0;   ///< process CPU time (all threads) of the same run
};

/// Runs `fn` once as a warm-up (unless `warm_up` is false), then `reps` times; returns the run
/// with the median wall time.
Timing median_run(int reps, bool warm_up, const std::function<void()>& fn) {
    if (warm_up) {
        fn();
    }
    std::vector<Timing> runs;
    for (int r = 0; r < reps; ++r) {
        const double c0 = cpu_seconds();
        const auto t0 = Clock::now();
        fn();
        runs.push_back(
            {std::chrono::duration<double>(Clock::now() - t0).count(), cpu_seconds() - c0});
    }
    std::sort(
        runs.begin(), runs.end(), [](const Timing& a, const Timing& b) { return a.wall < b.wall; });
    return runs[runs.size() / 2];
}

/// OpenCV's CalibrateDebevec as ln f⁻¹ in RGB order.
hdr::response::ResponseCurve opencv_curve(const std::vector<cv::Mat>& mats,
                                          const std::vector<float>& times,
                                          int samples,
                                          float lambda) {
    cv::Mat resp;
    cv::createCalibrateDebevec(samples, lambda, false)->process(mats, resp, times);
    hdr::response::ResponseCurve out;
    for (int c = 0; c < 3; ++c) {
        for (int z = 0; z < 256; ++z) {
            out.g[static_cast<size_t>(c)].push_back(
                std::log(std::max(resp.at<cv::Vec3f>(z)[2 - c], 1e-30f)));
        }
    }
    return out;
}

/// Worst channel's RMS of a - b over z = 5..250 after removing the mean difference.
double worst_rms(const hdr::response::ResponseCurve& a, const hdr::response::ResponseCurve& b) {
    double worst = 0.0;
    for (size_t c = 0; c < 3; ++c) {
        double mean = 0.0;
        for (size_t z = 5; z <= 250; ++z) {
            mean += a.g[c][z] - b.g[c][z];
        }
        mean /= 246.0;
        double ss = 0.0;
        for (size_t z = 5; z <= 250; ++z) {
            const double d = a.g[c][z] - b.g[c][z] - mean;
            ss += d * d;
        }
        worst = std::max(worst, std::sqrt(ss / 246.0));
    }
    return worst;
}

/// Desk.exr's RGB, negatives to 0, area-downscaled to at most `width` across.
hdr::Image held_out_scene(const std::string& path, int width) {
    auto r = hdr::io::read_image(path);
    if (!r.ok()) {
        return {};
    }
    cv::Mat m(r->height(), r->width(), CV_32FC3);
    for (int y = 0; y < r->height(); ++y) {
        for (int x = 0; x < r->width(); ++x) {
            for (int c = 0; c < 3; ++c) {
                m.at<cv::Vec3f>(y, x)[c] = std::max(0.0f, r->at(x, y, c));
            }
        }
    }
    const int f = (r->width() + width - 1) / width;
    cv::resize(m, m, cv::Size(r->width() / f, r->height() / f), 0, 0, cv::INTER_AREA);
    hdr::Image out(m.cols, m.rows, 3);
    for (int y = 0; y < m.rows; ++y) {
        for (int x = 0; x < m.cols; ++x) {
            for (int c = 0; c < 3; ++c) {
                out.at(x, y, c) = m.at<cv::Vec3f>(y, x)[c];
            }
        }
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path shared = HDR_SHARED_DATA_DIR;  // ../shared/data (CMake)
    std::string dir = (shared / "stacks/memorial").string();
    int opencv_max = 1000;
    int reps = 5;
    int cv_reps = 3;
    bool smoke = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--smoke") {
            smoke = true;
        } else if (i + 1 < argc && a == "--frames-dir") {
            dir = argv[++i];
        } else if (i + 1 < argc && a == "--opencv-max") {
            opencv_max = std::atoi(argv[++i]);
        } else if (i + 1 < argc && a == "--reps") {
            reps = std::max(1, std::atoi(argv[++i]));
        } else if (i + 1 < argc && a == "--cv-reps") {
            cv_reps = std::max(1, std::atoi(argv[++i]));
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 1;
        }
    }
    if (smoke) {
        reps = 1;
        cv_reps = 1;
    }
    const char* names[] = {"memorial0064.png", "memorial0066.png", "memorial0068.png"};
    const double times[] = {4.0, 1.0, 0.25};
    std::vector<cv::Mat> mats;
    std::vector<hdr::CodeImage> frames;
    for (const char* n : names) {
        cv::Mat m = cv::imread(dir + "/" + n, cv::IMREAD_COLOR);
        if (m.empty()) {
            std::fprintf(stderr, "%s/%s: cannot read (pass --frames-dir)\n", dir.c_str(), n);
            return 2;
        }
        frames.push_back(hdr::test::codes_from_bgr8(m));
        mats.push_back(std::move(m));
    }
    const std::vector<double> evs(std::begin(times), std::end(times));
    const std::vector<float> evs_f(std::begin(times), std::end(times));
    std::printf(
        "bench_response: %s, 3 frames %dx%d; median of %d runs after a warm-up (OpenCV: "
        "%d above 70 samples); %d hardware threads\n",
        dir.c_str(),
        frames[0].width,
        frames[0].height,
        reps,
        cv_reps,
        cv::getNumberOfCPUs());
    std::printf("%8s %22s %22s %22s %9s %9s\n",
                "samples",
                "ours, all threads",
                "ours, 1 thread",
                "OpenCV (1 thread)",
                "ratio",
                "ratio 1t");
    std::printf("%8s %22s %22s %22s %9s %9s\n",
                "",
                "wall / cpu (s)",
                "wall / cpu (s)",
                "wall / cpu (s)",
                "cv/ours",
                "cv/ours1");
    double last_theirs = -1.0;
    int last_n = 0;
    const std::vector<int> counts = smoke ? std::vector<int>{70} : std::vector<int>{70, 1000, 5000};
    for (int n : counts) {
        size_t used = 0;
        auto run_ours = [&](int threads) {
            hdr::response::DebevecParams p;
            p.samples.count = n;
            p.threads = threads;
            auto res = hdr::response::recover_response_debevec(frames, evs, p);
            if (!res.ok()) {
                std::fprintf(stderr, "ours failed: %s\n", res.error().to_string().c_str());
                std::exit(3);
            }
            used = res->report.samples_used;
        };
        const Timing ours = median_run(reps, !smoke, [&] { run_ours(0); });
        const Timing ours1 = median_run(reps, !smoke, [&] { run_ours(1); });
        char a[64];
        char b[64];
        std::snprintf(a, sizeof a, "%.4f / %.4f", ours.wall, ours.cpu);
        std::snprintf(b, sizeof b, "%.4f / %.4f", ours1.wall, ours1.cpu);
        if (n <= opencv_max) {
            const Timing theirs = median_run(n <= 70 ? reps : cv_reps, !smoke && n <= 70, [&] {
                cv::Mat response;
                cv::createCalibrateDebevec(n, 10.0f, false)->process(mats, response, evs_f);
            });
            last_theirs = theirs.wall;
            last_n = n;
            char c[64];
            std::snprintf(c, sizeof c, "%.4f / %.4f", theirs.wall, theirs.cpu);
            std::printf("%8d %22s %22s %22s %8.1fx %8.1fx   (ours used %zu samples)\n",
                        n,
                        a,
                        b,
                        c,
                        theirs.wall / ours.wall,
                        theirs.wall / ours1.wall,
                        used);
        } else if (last_theirs > 0.0) {
            // OpenCV's SVD of an (N·P + 257) × (N + 256) matrix costs at least ∝ N² (it is
            // ∝ N³): scaling the last measured time by (N / N_last)² is a lower bound.
            const double bound =
                last_theirs * (static_cast<double>(n) / last_n) * (static_cast<double>(n) / last_n);
            std::printf(
                "%8d %22s %22s %22s >=%6.0fx >=%6.0fx   (not run: OpenCV >= %.0f s by N^2 "
                "scaling of the %d-sample run; ours used %zu samples)\n",
                n,
                a,
                b,
                "not run",
                bound / ours.wall,
                bound / ours1.wall,
                bound,
                last_n,
                used);
        }
        std::fflush(stdout);
    }

    // Accuracy against a known response, on a scene the defaults were not tuned on.
    const hdr::Image scene = held_out_scene((shared / "hdr/Desk.exr").string(), smoke ? 64 : 200);
    if (scene.empty()) {
        std::fprintf(stderr, "%s: cannot read\n", (shared / "hdr/Desk.exr").c_str());
        return 2;
    }
    hdr::test::SyntheticStackParams sp;
    sp.frames = 6;
    sp.stops = 2.0;
    sp.full_well = 10000.0;
    sp.mid_exposure = 0.03;
    sp.seed = 2;
    const hdr::test::SyntheticStack s = hdr::test::make_synthetic_stack(scene, sp);
    std::vector<cv::Mat> smats;
    std::vector<float> st;
    for (size_t k = 0; k < s.frames.size(); ++k) {
        smats.push_back(hdr::test::to_mat_bgr8(s.frames[k]));
        st.push_back(static_cast<float>(s.exposure_values[k]));
    }
    std::printf(
        "\naccuracy: Desk.exr at %dx%d through the synthetic camera (6 frames, 2 stops, "
        "10,000 e-, seed 2), worst-channel RMS of g vs the truth (ln units):\n",
        scene.width(),
        scene.height());
    auto ours = hdr::response::recover_response_debevec(s.frames, s.exposure_values);
    if (!ours.ok()) {
        std::fprintf(stderr, "ours failed: %s\n", ours.error().to_string().c_str());
        return 3;
    }
    std::printf("  ours (defaults: 1000 samples, lambda 30):        %.4f\n",
                worst_rms(ours->curve, s.truth));
    std::printf("  OpenCV at its defaults (70 samples, lambda 10):  %.4f\n",
                worst_rms(opencv_curve(smats, st, 70, 10.0f), s.truth));
    if (!smoke && opencv_max >= 1000) {
        std::printf("  OpenCV at our sample count (1000, lambda 10):    %.4f\n",
                    worst_rms(opencv_curve(smats, st, 1000, 10.0f), s.truth));
    }
    return 0;
}
