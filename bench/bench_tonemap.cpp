// SPDX-License-Identifier: MIT
// Ward histogram adjustment with the whole human visibility model (tone-map --human) on a
// ~10-megapixel radiance map, file in to file out, against OpenCV's TonemapDrago and
// TonemapReinhard doing the same job (their own .hdr read and PNG write) in this process.
//
//   ./build/bench/bench_tonemap [--megapixels=10] [--grain=0] [benchmark flags]
//
// --grain=G multiplies every pixel by a seeded uniform factor in [1 - G, 1 + G], like the
// noise of a photograph. The default scene is smooth and its PNG tiny (0.4 MB). With
// --grain=0.03 ours is 1.7 MB (acuity blurs the noise of the dark room) and the write costs
// about 0.04 s more; an unblurred noisy 10 MP picture gives a ~14 MB PNG whose encoding alone
// costs about 0.3 s of CPU (zlib level 1 with OpenCV's default SUB filter and RLE strategy,
// the fastest of OpenCV's settings; an explicit level makes libpng try all five filters per row,
// 1.5-3x slower; libdeflate level 1 took 30% less CPU for a 10% larger file).
//
// "ours/ward_human/cli_process" runs the tone-map CLI (build/apps/tone-map) on the same file as
// a child process: its CPU includes loading ~140 shared libraries (Debian's OpenCV imgcodecs
// pulls in GDAL), about 0.15 s.
//
// Prints wall and process-CPU time (getrusage: all threads, user + system) per pipeline, the
// ratios peer / ours, and our CPU time against the budget: a third of Radiance's
// `pcond -h` (~1.5-1.9 s CPU on 8-10 MP on the project machine), i.e. CPU / 1.5 s < 0.333.
// pcond itself is not installable here (Debian 12 has no radiance package), so the budget is
// the measured figure, not a run. CPU time inflates when the 2-core machine is shared
// (the load average is printed before and after); the peer ratios are less sensitive to that.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/photo.hpp>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include "hdr/core/rng.h"
#include "hdr/io/ldr.h"
#include "hdr/io/rgbe.h"
#include "hdr/tonemap/ward_histogram.h"

namespace {

std::string g_input;
std::string g_dir;

double process_cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A synthetic interior-with-window scene spanning ~7 decades: a dim textured room
// (0.01-5 cd/m²), a bright window (1e3-1e4 cd/m²) and a small sun-like source (1e6 cd/m²).
hdr::Image make_scene(int w, int h, double grain) {
    hdr::Image im(w, h, 3);
    hdr::Rng rng(42);
    for (int y = 0; y < h; ++y) {
        float* p = im.row(y);
        for (int x = 0; x < w; ++x, p += 3) {
            const double u = static_cast<double>(x) / w;
            const double v = static_cast<double>(y) / h;
            double l = 0.05 + 2.0 * v * v +
                       0.6 * (0.5 + 0.5 * std::sin(40.0 * u) * std::cos(30.0 * v)) *
                           (0.5 + 0.5 * std::sin(400.0 * u + 300.0 * v));
            double r = 1.0, g = 0.9, b = 0.7;  // warm room light
            if (u > 0.55 && u < 0.9 && v > 0.1 && v < 0.5) {
                l = 1e3 * (1.0 + 9.0 * (0.5 - v) / 0.4);  // window: sky
                r = 0.7, g = 0.85, b = 1.2;
                const double du = u - 0.7, dv = (v - 0.2) * h / w;
                if (du * du + dv * dv < 1e-4) {
                    l = 1e6, r = g = b = 1.0;
                }
            } else if (u < 0.2 && v > 0.6) {
                l *= 0.005;  // a dark corner, mesopic/scotopic
            }
            if (grain > 0.0) {
                l *= 1.0 + grain * (2.0 * rng.uniform_double() - 1.0);
            }
            const double k = l / 179.0 / (0.2126 * r + 0.7152 * g + 0.0722 * b);
            p[0] = static_cast<float>(k * r);
            p[1] = static_cast<float>(k * g);
            p[2] = static_cast<float>(k * b);
        }
    }
    return im;
}

struct Timing {
    double wall = 0.0;
    double cpu = 0.0;
    double min_cpu = 1e300;
    double min_wall = 1e300;
    int n = 0;

    void add(double wall_s, double cpu_s) {
        wall += wall_s;
        cpu += cpu_s;
        min_cpu = std::min(min_cpu, cpu_s);
        min_wall = std::min(min_wall, wall_s);
        ++n;
    }
};

constexpr double kPcondCpuSeconds = 1.5;  // the issue: pcond -h, 8-10 MP, lower end

std::string load_average() {
    double l[3] = {0, 0, 0};
    if (getloadavg(l, 3) != 3) {
        return "unknown";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f", l[0], l[1], l[2]);
    return buf;
}

std::map<std::string, Timing> g_times;

template <typename F>
void timed(benchmark::State& state, const std::string& name, F&& run) {
    for (auto _ : state) {
        const double c0 = process_cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        run();
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        g_times[name].add(wall, process_cpu_seconds() - c0);
        state.SetIterationTime(wall);
    }
    const Timing& t = g_times[name];
    state.counters["process_cpu_s"] = t.cpu / std::max(1, t.n);
}

void BM_Ours_WardHuman(benchmark::State& state) {
    timed(state, "ours", [] {
        auto im = hdr::io::read_rgbe(g_input);
        if (!im.ok()) {
            std::fprintf(stderr, "%s\n", im.error().to_string().c_str());
            std::abort();
        }
        hdr::tonemap::WardParams p;
        p.human = hdr::tonemap::HumanVisibility::all();
        p.fov_degrees = 60.0;
        auto r = hdr::tonemap::tonemap_ward(std::move(*im), p);
        if (!r.ok()) {
            std::abort();
        }
        auto w = hdr::io::write_ldr(g_dir + "/ours.png", std::move(r->image), 8, 95);
        if (!w.ok()) {
            std::abort();
        }
    });
}

// Stage breakdown of our pipeline (read, map, write), for profiling.
void BM_Ours_Stages(benchmark::State& state) {
    auto im = hdr::io::read_rgbe(g_input);
    hdr::tonemap::WardParams p;
    p.human = hdr::tonemap::HumanVisibility::all();
    p.fov_degrees = 60.0;
    auto r = hdr::tonemap::tonemap_ward(*im, p);
    const int stage = static_cast<int>(state.range(0));
    timed(state, "stage" + std::to_string(stage), [&] {
        if (stage == 0) {
            benchmark::DoNotOptimize(hdr::io::read_rgbe(g_input).ok());
        } else if (stage == 1) {
            benchmark::DoNotOptimize(hdr::tonemap::tonemap_ward(*im, p).ok());
        } else {
            benchmark::DoNotOptimize(hdr::io::write_ldr(g_dir + "/s.png", r->image, 8, 95).ok());
        }
    });
}

template <typename MakeOp>
void opencv_pipeline(const std::string& out, MakeOp make) {
    cv::Mat hdr = cv::imread(g_input, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
    if (hdr.empty()) {
        std::abort();
    }
    cv::Mat ldr;
    make()->process(hdr, ldr);
    cv::Mat out8;
    ldr.convertTo(out8, CV_8UC3, 255.0);
    cv::imwrite(g_dir + "/" + out, out8);
}

void BM_OpenCV_Drago(benchmark::State& state) {
    timed(state, "drago", [] {
        opencv_pipeline("drago.png", [] { return cv::createTonemapDrago(2.2f); });
    });
}

void BM_OpenCV_Reinhard(benchmark::State& state) {
    timed(state, "reinhard", [] {
        opencv_pipeline("reinhard.png", [] { return cv::createTonemapReinhard(2.2f); });
    });
}

// The tone-map CLI as a separate process, file to file (its CPU time from wait4: the whole
// process, including loading its ~140 shared libraries, which Debian's OpenCV imgcodecs pulls
// in through GDAL). Skipped when the binary is not next to this one (build/apps/tone-map).
std::string g_cli;

void BM_Cli_WardHuman(benchmark::State& state) {
    for (auto _ : state) {
        const std::string out = g_dir + "/cli.png";
        std::vector<std::string> args = {g_cli, "-q", "--human", "--fov", "60", g_input, "-o", out};
        std::vector<char*> argv;
        for (std::string& a : args) {
            argv.push_back(a.data());
        }
        argv.push_back(nullptr);
        const auto t0 = std::chrono::steady_clock::now();
        pid_t pid = 0;
        if (posix_spawn(&pid, g_cli.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
            state.SkipWithError("cannot start tone-map");
            return;
        }
        int status = 0;
        rusage u{};
        wait4(pid, &status, 0, &u);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            state.SkipWithError("tone-map failed");
            return;
        }
        const double cpu = u.ru_utime.tv_sec + u.ru_stime.tv_sec +
                           1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
        g_times["cli"].add(wall, cpu);
        state.SetIterationTime(wall);
    }
}

}  // namespace

int main(int argc, char** argv) {
#ifdef __GLIBC__
    // Every run as cold as a fresh process: without this glibc raises its mmap threshold after
    // the first 25-32 MB buffer is freed and later runs reuse already-faulted heap memory, which
    // on this VM is worth 0.05-0.1 s of CPU per run (first-touch page faults).
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
    double megapixels = 10.0;
    double grain = 0.0;
    for (int i = 1; i < argc; ++i) {
        if (std::strncmp(argv[i], "--megapixels=", 13) == 0) {
            megapixels = std::atof(argv[i] + 13);
        } else if (std::strncmp(argv[i], "--grain=", 8) == 0) {
            grain = std::atof(argv[i] + 8);
        }
    }
    const int w = static_cast<int>(std::lround(std::sqrt(megapixels * 1e6 * 3.0 / 2.0)));
    const int h = static_cast<int>(std::lround(w * 2.0 / 3.0));
    g_dir = (std::filesystem::temp_directory_path() / ("bench_tonemap_" + std::to_string(getpid())))
                .string();
    std::filesystem::create_directories(g_dir);
    g_input = g_dir + "/scene.hdr";
    if (auto wr = hdr::io::write_rgbe(g_input, make_scene(w, h, grain)); !wr.ok()) {
        std::fprintf(
            stderr, "cannot write %s: %s\n", g_input.c_str(), wr.error().to_string().c_str());
        return 1;
    }
    std::printf("input: %dx%d (%.1f MP) RLE RGBE, %.0f MB, grain %.3f\n",
                w,
                h,
                w * h / 1e6,
                std::filesystem::file_size(g_input) / 1e6,
                grain);

    std::printf("load average before: %s\n", load_average().c_str());
    benchmark::RegisterBenchmark("ours/ward_human/file_to_file", BM_Ours_WardHuman)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(5);
    benchmark::RegisterBenchmark("ours/stage(0=read,1=map,2=write)", BM_Ours_Stages)
        ->Arg(0)
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(3);
    g_cli = (std::filesystem::path(argv[0]).parent_path() / ".." / "apps" / "tone-map").string();
    if (std::filesystem::exists(g_cli)) {
        benchmark::RegisterBenchmark("ours/ward_human/cli_process", BM_Cli_WardHuman)
            ->Unit(benchmark::kMillisecond)
            ->UseManualTime()
            ->Iterations(3);
    }
    benchmark::RegisterBenchmark("opencv/drago/file_to_file", BM_OpenCV_Drago)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(3);
    benchmark::RegisterBenchmark("opencv/reinhard/file_to_file", BM_OpenCV_Reinhard)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(3);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();

    auto mean = [](const Timing& t, bool cpu) { return (cpu ? t.cpu : t.wall) / std::max(1, t.n); };
    std::printf("\nload average after: %s\n", load_average().c_str());
    const Timing& ours = g_times["ours"];
    if (ours.n > 0) {
        std::printf(
            "ours (Ward + human, file to file): mean %.3f s wall, %.3f s CPU; best %.3f s "
            "wall, %.3f s CPU (%d runs)\n",
            mean(ours, false),
            mean(ours, true),
            ours.min_wall,
            ours.min_cpu,
            ours.n);
        std::error_code ec;
        const auto png_bytes = std::filesystem::file_size(g_dir + "/ours.png", ec);
        std::printf("  our PNG: %.1f MB\n", ec ? 0.0 : png_bytes / 1e6);
        const char* stage_names[] = {"read .hdr", "map", "write .png"};
        for (int k = 0; k < 3; ++k) {
            const Timing& t = g_times["stage" + std::to_string(k)];
            if (t.n > 0) {
                std::printf("  stage %-10s: %.3f s wall, %.3f s CPU (mean)\n",
                            stage_names[k],
                            mean(t, false),
                            mean(t, true));
            }
        }
        std::printf("budget: CPU / pcond -h (%.1f s) = %.3f mean, %.3f best (target < 0.333)\n",
                    kPcondCpuSeconds,
                    mean(ours, true) / kPcondCpuSeconds,
                    ours.min_cpu / kPcondCpuSeconds);
        const Timing& cli = g_times["cli"];
        if (cli.n > 0) {
            std::printf(
                "tone-map process (same job, whole process): mean %.3f s wall, %.3f s CPU;"
                " CPU / pcond -h = %.3f\n",
                mean(cli, false),
                mean(cli, true),
                mean(cli, true) / kPcondCpuSeconds);
        }
        for (const char* peer : {"drago", "reinhard"}) {
            const Timing& t = g_times[peer];
            if (t.n == 0) {
                continue;
            }
            std::printf(
                "opencv %-8s: %.3f s wall, %.3f s CPU; ratio peer/ours: wall %.2fx, CPU %.2fx\n",
                peer,
                mean(t, false),
                mean(t, true),
                mean(t, false) / mean(ours, false),
                mean(t, true) / mean(ours, true));
        }
    }
    std::filesystem::remove_all(g_dir);
    return 0;
}
