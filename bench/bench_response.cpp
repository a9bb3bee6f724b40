// SPDX-License-Identifier: MIT
// Camera response recovery: our Debevec–Malik solver (Ceres, Schur-eliminated ln E) against
// OpenCV 4.6's cv::createCalibrateDebevec (dense SVD of the whole system, single precision) on
// the same stack, at equal sample counts, in one process; prints the time ratios.
//
//   ./build/bench/bench_response [--frames-dir DIR] [--opencv-max N] [--reps R]
//
// The stack is three frames of the Memorial Church set (memorial0064/66/68.png, 4 s, 1 s,
// 1/4 s, 512x768) from ../shared/data/stacks/memorial beside the checkout, or --frames-dir.
// OpenCV's cost grows as the cube of the sample count (an (N·P + 257) × (N + 256) SVD per
// channel): about 25 s at 1000 samples on a loaded 2-core machine, and far beyond a one-minute
// run at 5000 (an estimated 2-3 hours), so by default OpenCV runs at 70 and 1000 samples only
// and the 5000 row prints our time with OpenCV marked "not run"; pass --opencv-max 5000 to run
// it anyway. OpenCV's `samples` picks a grid of about that many points; we pass the same
// count to our selection. Both times include sample selection.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/photo.hpp>

#include "hdr/core/code_image.h"
#include "hdr/response/debevec.h"

#include "support/cv_codes.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    std::string dir =
        (std::filesystem::path(__FILE__).parent_path() / "../../shared/data/stacks/memorial")
            .lexically_normal()
            .string();
    int opencv_max = 1000;
    int reps = 3;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--frames-dir") {
            dir = argv[i + 1];
        } else if (a == "--opencv-max") {
            opencv_max = std::atoi(argv[i + 1]);
        } else if (a == "--reps") {
            reps = std::max(1, std::atoi(argv[i + 1]));
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 1;
        }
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
    std::printf("stack: %s, 3 frames %dx%d; best of %d runs (OpenCV: 1 run above 70 samples)\n",
                dir.c_str(),
                frames[0].width,
                frames[0].height,
                reps);
    std::printf("%8s %12s %12s %10s\n", "samples", "ours (s)", "opencv (s)", "ratio");
    double last_theirs = -1.0;
    int last_n = 0;
    for (int n : {70, 1000, 5000}) {
        hdr::response::DebevecParams p;
        p.samples.count = n;
        double ours = 1e30;
        size_t used = 0;
        for (int r = 0; r < reps; ++r) {
            const auto t0 = Clock::now();
            auto res = hdr::response::recover_response_debevec(frames, evs, p);
            ours = std::min(ours, seconds_since(t0));
            if (!res.ok()) {
                std::fprintf(stderr, "ours failed: %s\n", res.error().to_string().c_str());
                return 3;
            }
            used = res->report.samples_used;
        }
        double theirs = -1.0;
        if (n <= opencv_max) {
            theirs = 1e30;
            const int cv_reps = n <= 70 ? reps : 1;
            for (int r = 0; r < cv_reps; ++r) {
                cv::Mat response;
                const auto t0 = Clock::now();
                cv::createCalibrateDebevec(n, 10.0f, false)->process(mats, response, evs_f);
                theirs = std::min(theirs, seconds_since(t0));
            }
        }
        if (theirs >= 0.0) {
            last_theirs = theirs;
            last_n = n;
            std::printf("%8d %12.4f %12.4f %9.1fx   (ours used %zu samples)\n",
                        n,
                        ours,
                        theirs,
                        theirs / ours,
                        used);
        } else if (last_theirs > 0.0) {
            // OpenCV's SVD of an (N·P + 257) × (N + 256) matrix costs at least ∝ N² (it is
            // ∝ N³): scaling the last measured time by (N / N_last)² is a lower bound.
            const double bound =
                last_theirs * (static_cast<double>(n) / last_n) * (static_cast<double>(n) / last_n);
            std::printf(
                "%8d %12.4f %12s >=%7.0fx   (not run: OpenCV >= %.0f s by N^2 scaling of"
                " the %d-sample run; ours used %zu samples)\n",
                n,
                ours,
                "not run",
                bound / ours,
                bound,
                last_n,
                used);
        } else {
            std::printf(
                "%8d %12.4f %12s %10s   (ours used %zu samples)\n", n, ours, "not run", "-", used);
        }
        std::fflush(stdout);
    }
    return 0;
}
