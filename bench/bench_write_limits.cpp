// SPDX-License-Identifier: MIT
// What "no value lost" costs a writer (issue #20): libhdr's EXR writer, which scans the pixels
// to choose half or float (and to report clamps), against OpenCV's half EXR writer, which
// converts blindly (values past 65504 become inf), and against our own writer told "half" (no
// scan); and the RGBE writer with and without its WriteReport scan. Same 12-megapixel image,
// same compression, runs alternated, median of --runs, wall and CPU time side by side.
//
//   ./build/bench/bench_write_limits [--width=4000] [--height=3000] [--runs=7] [--dir=/tmp]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/resource.h>

#include "hdr/core/image.h"
#include "hdr/core/rng.h"
#include "hdr/io/image_io.h"

namespace {

// OpenCV 4.6 keeps its EXR codec off unless this is set; it is read at the first EXR call.
const bool kOpenCvExrEnabled = ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0) == 0;

double cpu_seconds() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Timing {
    std::vector<double> wall, cpu;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// A sky-like gradient over seven decades (1e-3 .. 1e4: fits half) with 2% noise.
hdr::Image make_image(int w, int h) {
    hdr::Image im(w, h, 3);
    hdr::Rng rng(7);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const double base = std::pow(10.0, -3.0 + 7.0 * (double(x) / w) * (1.0 - 0.5 * y / h));
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) =
                    static_cast<float>(base * (1.0 + 0.02 * (2.0 * rng.uniform_double() - 1.0)));
            }
        }
    }
    return im;
}

std::string arg(int argc, char** argv, const std::string& name, const std::string& def) {
    const std::string key = "--" + name + "=";
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]).rfind(key, 0) == 0) {
            return std::string(argv[i]).substr(key.size());
        }
    }
    return def;
}

}  // namespace

int main(int argc, char** argv) {
    (void)kOpenCvExrEnabled;
    const int w = std::stoi(arg(argc, argv, "width", "4000"));
    const int h = std::stoi(arg(argc, argv, "height", "3000"));
    const int runs = std::stoi(arg(argc, argv, "runs", "7"));
    const std::filesystem::path dir =
        std::filesystem::path(arg(argc, argv, "dir", "/tmp")) / "bench_write_limits";
    std::filesystem::create_directories(dir);
    const hdr::Image im = make_image(w, h);
    cv::Mat bgr(h, w, CV_32FC3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float* p = im.pixel(x, y);
            bgr.at<cv::Vec3f>(y, x) = cv::Vec3f(p[2], p[1], p[0]);
        }
    }
    hdr::io::WriteOptions forced_half;
    forced_half.half = true;

    struct Case {
        const char* name;
        std::function<bool()> run;
    };

    const std::string exr = (dir / "x.exr").string();
    const std::string hdr_file = (dir / "x.hdr").string();
    std::vector<Case> cases = {
        {"ours EXR default (scan, half chosen, report)",
         [&] {
             hdr::io::WriteReport r;
             return hdr::io::write_image(exr, im, {}, &r).ok() && r.exr_half;
         }},
        {"ours EXR --half (no scan)",
         [&] { return hdr::io::write_image(exr, im, forced_half).ok(); }},
        {"OpenCV imwrite EXR half (no check)",
         [&] {
             return cv::imwrite(exr,
                                bgr,
                                {cv::IMWRITE_EXR_TYPE,
                                 cv::IMWRITE_EXR_TYPE_HALF,
                                 cv::IMWRITE_EXR_COMPRESSION,
                                 cv::IMWRITE_EXR_COMPRESSION_ZIP});
         }},
        {"ours RGBE with report (scan)",
         [&] {
             hdr::io::WriteReport r;
             return hdr::io::write_image(hdr_file, im, {}, &r).ok();
         }},
        {"ours RGBE without report", [&] { return hdr::io::write_image(hdr_file, im).ok(); }},
    };
    std::vector<Timing> t(cases.size());
    for (int r = 0; r < runs + 1; ++r) {  // the first round warms caches and is dropped
        for (size_t k = 0; k < cases.size(); ++k) {
            const double c0 = cpu_seconds();
            const auto w0 = std::chrono::steady_clock::now();
            if (!cases[k].run()) {
                std::fprintf(stderr, "bench_write_limits: %s failed\n", cases[k].name);
                return 1;
            }
            const double wall =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
            if (r > 0) {
                t[k].wall.push_back(wall);
                t[k].cpu.push_back(cpu_seconds() - c0);
            }
        }
    }
    std::printf("%dx%d RGB float, ZIP, median of %d runs (wall / CPU, seconds)\n", w, h, runs);
    for (size_t k = 0; k < cases.size(); ++k) {
        std::printf("  %-46s %7.3f / %7.3f\n", cases[k].name, median(t[k].wall), median(t[k].cpu));
    }
    std::printf("ratio OpenCV half / ours default: wall %.2f, CPU %.2f\n",
                median(t[2].wall) / median(t[0].wall),
                median(t[2].cpu) / median(t[0].cpu));
    std::printf("scan cost, ours default / ours --half: wall %.3f, CPU %.3f\n",
                median(t[0].wall) / median(t[1].wall),
                median(t[0].cpu) / median(t[1].cpu));
    std::printf("RGBE report cost, with / without: wall %.3f, CPU %.3f\n",
                median(t[3].wall) / median(t[4].wall),
                median(t[3].cpu) / median(t[4].cpu));
    std::filesystem::remove_all(dir);
    return 0;
}
