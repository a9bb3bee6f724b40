// SPDX-License-Identifier: MIT
// Ward histogram adjustment with the whole human visibility model (tone-map --human) on a
// ~10-megapixel radiance map, file in to file out, against OpenCV's TonemapDrago and
// TonemapReinhard doing the same job (their own .hdr read and PNG write) in this process.
//
//   ./build/bench/bench_tonemap [--megapixels=10] [--grain=0] [--rounds=5]
//                               [--radiance-bin=DIR] [--write-scene=PATH] [--input=FILE.hdr]
//                               [--pcond-only] [--plain] [benchmark flags]
//
// --write-scene=PATH writes the input scene there and exits (for timing other commands on it).
// --input=FILE.hdr times that file instead of the synthetic scene (its VIEW, else pcond's
// default view, for both sides). --pcond-only runs only the side-by-side processes below;
// --plain adds a round of tone-map without --human against pcond without -h.
//
// "ours/ward_human/file_to_file" is the in-memory path (read_rgbe, tonemap_ward, write_ldr);
// "ours/ward_human/streamed" the band path the tone-map CLI takes for .hdr -> .png
// (io::RgbeRowReader, tonemap::tonemap_ward_rows, io::write_png_rows: same bytes).
//
// --grain=G multiplies every pixel by a seeded uniform factor in [1 - G, 1 + G], like the
// noise of a photograph. The default scene is smooth and its PNG small (1.6 MB in the issue
// #19 runs of docs/measurements.md). With
// --grain=0.03 ours is 1.7 MB (acuity blurs the noise of the dark room) and the write costs
// about 0.04 s more; an unblurred noisy 10 MP picture gives a ~14 MB PNG whose encoding alone
// costs about 0.3 s of CPU (zlib level 1 with OpenCV's default SUB filter and RLE strategy,
// the fastest of OpenCV's settings; an explicit level makes libpng try all five filters per row,
// 1.5-3x slower; libdeflate level 1 took 30% less CPU for a 10% larger file, but it cannot end
// a segment without a final block, which io/png_rows.cpp's parallel segments need), spread
// over the thread pool since #19.
//
// "ours/ward_human/cli_process" runs the tone-map CLI (build/apps/tone-map) on the same file as
// a child process: its CPU includes loading its shared libraries (37 since #19, when it stopped
// loading OpenCV's imgcodecs, whose Debian build pulls in GDAL and ~110 more; docs/measurements.md
// "#19 speed" has the start-up before and after).
//
// Prints wall and process-CPU time (getrusage: all threads, user + system) per pipeline and the
// ratios peer / ours. CPU time inflates when the 2-core machine is shared (the load average is
// printed before and after); the peer ratios are less sensitive to that.
//
// Side by side with Radiance's pcond (issue #19), when ../shared/tools/radiance/bin holds it
// (found from this binary's path, build/bench/ -> ../../../shared/tools/radiance/bin, or
// --radiance-bin=DIR): `tone-map -q --human scene.hdr -o out.png` and
// `pcond -h scene.hdr out.hdr` as child processes, alternately, --rounds=N times (default 5),
// each on the same file, whose VIEW line gives both the same 60° field of view. Prints the
// medians of wall and CPU time (wait4: the whole child, all threads, user + system) and of
// peak RSS, and the ratios pcond / tone-map. pcond writes its display values as RGBE, we an
// 8-bit PNG (costlier to encode), so the file formats favour pcond a little. No peer time is
// typed in: every figure is measured in this run.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/photo.hpp>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"
#include "hdr/io/ldr.h"
#include "hdr/io/png_rows.h"
#include "hdr/io/rgbe.h"
#include "hdr/io/rgbe_rows.h"
#include "hdr/tonemap/ward_histogram.h"
#include "hdr/tonemap/ward_rows.h"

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
        hdr::tonemap::WardParams p;  // the field of view from the file's VIEW line
        p.human = hdr::tonemap::HumanVisibility::all();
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

// The band path (ward_rows.h), file to file, as tone-map runs it for .hdr -> .png.
void BM_Ours_WardHumanStreamed(benchmark::State& state) {
    timed(state, "streamed", [] {
        auto reader = hdr::io::RgbeRowReader::open(g_input);
        if (!reader.ok()) {
            std::abort();
        }
        hdr::tonemap::RowSource src;
        src.width = reader->width();
        src.height = reader->height();
        src.metadata = reader->metadata();
        src.read = [&](int y, std::span<float> rows) -> hdr::Result<void> {
            if (y == 0 && reader->next_row() != 0) {
                HDR_RETURN_IF_ERROR(reader->rewind());
            }
            return reader->read_rows(rows);
        };
        hdr::tonemap::WardParams p;
        p.human = hdr::tonemap::HumanVisibility::all();
        auto w = hdr::io::write_png_rows(
            g_dir + "/streamed.png",
            {src.width, src.height, 3, 8},
            [&](hdr::io::PngRowWriter& png) -> hdr::Result<void> {
                hdr::tonemap::RowSink sink;
                sink.begin = [&](const hdr::Metadata& m) { return png.begin(m); };
                sink.write = [&](int, std::span<const float> rows) { return png.write_rows(rows); };
                auto r = hdr::tonemap::tonemap_ward_rows(src, sink, p);
                return r.ok() ? hdr::Result<void>{} : hdr::Result<void>(r.error());
            });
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
// process, including loading its shared libraries). Skipped when the binary is not next to this
// one (build/apps/tone-map).
std::string g_cli;

struct ChildRun {
    bool ok = false;
    double wall = 0.0;
    double cpu = 0.0;
    double max_rss_mb = 0.0;
};

// Runs `args` (args[0] the program's path) with `path_prefix` put before PATH, waits for it and
// returns its wall time and CPU time (wait4) and its peak resident set. The peak comes from
// GNU time (/usr/bin/time -f %M) run in between when it is installed (0 otherwise): Linux
// carries the hiwater mark of the spawning process's memory into a vforked child's ru_maxrss
// at exec, so wait4 would report this benchmark's own size.
ChildRun run_child(std::vector<std::string> args, const std::string& path_prefix) {
    const std::string rss_file = g_dir + "/rss.txt";
    const bool gnu_time = std::filesystem::exists("/usr/bin/time");
    if (gnu_time) {
        args.insert(args.begin(), {"/usr/bin/time", "-f", "%M", "-o", rss_file});
    }
    std::vector<std::string> env_strings;
    for (char** e = environ; *e != nullptr; ++e) {
        if (std::strncmp(*e, "PATH=", 5) != 0) {
            env_strings.emplace_back(*e);
        }
    }
    const char* old_path = std::getenv("PATH");
    env_strings.push_back("PATH=" + (path_prefix.empty() ? "" : path_prefix + ":") +
                          (old_path != nullptr ? old_path : "/usr/bin:/bin"));
    std::vector<char*> envp;
    for (std::string& e : env_strings) {
        envp.push_back(e.data());
    }
    envp.push_back(nullptr);
    std::vector<char*> argv;
    for (std::string& a : args) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    ChildRun r;
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = 0;
    if (posix_spawn(&pid, args[0].c_str(), nullptr, nullptr, argv.data(), envp.data()) != 0) {
        return r;
    }
    int status = 0;
    rusage u{};
    wait4(pid, &status, 0, &u);
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpu =
        u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (gnu_time) {
        std::FILE* f = std::fopen(rss_file.c_str(), "r");
        long kb = 0;
        if (f != nullptr) {
            if (std::fscanf(f, "%ld", &kb) != 1) {
                kb = 0;
            }
            std::fclose(f);
        }
        r.max_rss_mb = kb / 1024.0;
    }
    return r;
}

double median(std::vector<double> v) {
    if (v.empty()) {
        return 0.0;
    }
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// tone-map (streamed, the default for .hdr -> .png), tone-map --in-memory and pcond, with or
// without the human model, alternately, `rounds` times each; prints medians and ratios.
void compare_with_pcond(const std::string& radiance_bin, int rounds, bool human) {
    const std::string pcond = radiance_bin + "/pcond";
    if (!std::filesystem::exists(pcond) || !std::filesystem::exists(radiance_bin + "/pfilt")) {
        std::printf("\npcond side by side: skipped, no pcond/pfilt in %s\n", radiance_bin.c_str());
        return;
    }
    if (!std::filesystem::exists(g_cli)) {
        std::printf("\npcond side by side: skipped, no tone-map at %s\n", g_cli.c_str());
        return;
    }
    std::vector<double> sw, sc, sm, ow, oc, om, pw, pc, pm;
    const std::string ours_h = human ? "--human" : "--op=ward";
    for (int i = 0; i < rounds; ++i) {
        const ChildRun s =
            run_child({g_cli, "-q", ours_h, g_input, "-o", g_dir + "/cli_stream.png"}, "");
        const ChildRun o = run_child(
            {g_cli, "-q", ours_h, "--in-memory", g_input, "-o", g_dir + "/cli_cmp.png"}, "");
        std::vector<std::string> pargs = {pcond, g_input, g_dir + "/pcond.hdr"};
        if (human) {
            pargs.insert(pargs.begin() + 1, "-h");
        }
        const ChildRun p = run_child(pargs, radiance_bin);
        if (!s.ok || !o.ok || !p.ok) {
            std::printf("\npcond side by side: a run failed (tone-map %d/%d, pcond %d)\n",
                        s.ok,
                        o.ok,
                        p.ok);
            return;
        }
        sw.push_back(s.wall), sc.push_back(s.cpu), sm.push_back(s.max_rss_mb);
        ow.push_back(o.wall), oc.push_back(o.cpu), om.push_back(o.max_rss_mb);
        pw.push_back(p.wall), pc.push_back(p.cpu), pm.push_back(p.max_rss_mb);
    }
    const char* ours_name = human ? "tone-map -q --human" : "tone-map -q        ";
    const char* pcond_name = human ? "pcond -h           " : "pcond              ";
    std::printf(
        "\nside by side, whole processes, file to file, %d alternating rounds (medians):\n"
        "  %s (bands)      : %.3f s wall, %.3f s CPU, peak RSS %.1f MB\n"
        "  %s --in-memory  : %.3f s wall, %.3f s CPU, peak RSS %.1f MB\n"
        "  %s              : %.3f s wall, %.3f s CPU, peak RSS %.1f MB\n"
        "  pcond / tone-map (bands)    : wall %.2fx, CPU %.2fx (targets: >= 5x wall, >= 2x CPU)\n"
        "  pcond / tone-map --in-memory: wall %.2fx, CPU %.2fx\n",
        rounds,
        ours_name,
        median(sw),
        median(sc),
        median(sm),
        ours_name,
        median(ow),
        median(oc),
        median(om),
        pcond_name,
        median(pw),
        median(pc),
        median(pm),
        median(pw) / median(sw),
        median(pc) / median(sc),
        median(pw) / median(ow),
        median(pc) / median(oc));
}

void BM_Cli_WardHuman(benchmark::State& state) {
    for (auto _ : state) {
        const std::string out = g_dir + "/cli.png";
        std::vector<std::string> args = {g_cli, "-q", "--human", g_input, "-o", out};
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
    int rounds = 5;
    std::string scene_out;  // --write-scene=PATH: write the input scene there and stop
    std::string input;      // --input=FILE.hdr: time this file
    bool pcond_only = false;
    bool plain = false;
    std::string radiance_bin = (std::filesystem::path(argv[0]).parent_path() / ".." / ".." / ".." /
                                "shared" / "tools" / "radiance" / "bin")
                                   .lexically_normal()
                                   .string();
    for (int i = 1; i < argc; ++i) {
        if (std::strncmp(argv[i], "--megapixels=", 13) == 0) {
            megapixels = std::atof(argv[i] + 13);
        } else if (std::strncmp(argv[i], "--grain=", 8) == 0) {
            grain = std::atof(argv[i] + 8);
        } else if (std::strncmp(argv[i], "--rounds=", 9) == 0) {
            rounds = std::max(1, std::atoi(argv[i] + 9));
        } else if (std::strncmp(argv[i], "--radiance-bin=", 15) == 0) {
            radiance_bin = argv[i] + 15;
        } else if (std::strncmp(argv[i], "--write-scene=", 14) == 0) {
            scene_out = argv[i] + 14;
        } else if (std::strncmp(argv[i], "--input=", 8) == 0) {
            input = argv[i] + 8;
        } else if (std::strcmp(argv[i], "--pcond-only") == 0) {
            pcond_only = true;
        } else if (std::strcmp(argv[i], "--plain") == 0) {
            plain = true;
        }
    }
    const int w = static_cast<int>(std::lround(std::sqrt(megapixels * 1e6 * 3.0 / 2.0)));
    const int h = static_cast<int>(std::lround(w * 2.0 / 3.0));
    g_dir = (std::filesystem::temp_directory_path() / ("bench_tonemap_" + std::to_string(getpid())))
                .string();
    std::filesystem::create_directories(g_dir);
    g_cli = (std::filesystem::path(argv[0]).parent_path() / ".." / "apps" / "tone-map").string();
    if (!input.empty()) {
        g_input = input;
        auto reader = hdr::io::RgbeRowReader::open(input);
        if (!reader.ok()) {
            std::fprintf(stderr, "%s\n", reader.error().to_string().c_str());
            return 1;
        }
        std::printf("input: %s, %dx%d (%.1f MP), %.0f MB\n",
                    input.c_str(),
                    reader->width(),
                    reader->height(),
                    reader->width() * static_cast<double>(reader->height()) / 1e6,
                    std::filesystem::file_size(input) / 1e6);
    }
    g_input = input.empty() ? g_dir + "/scene.hdr" : input;
    hdr::Image scene = input.empty() ? make_scene(w, h, grain) : hdr::Image(1, 1, 3);
    // A 60° perspective view, for pcond and us alike.
    const double vv =
        2.0 * std::atan(std::tan(30.0 * std::acos(-1.0) / 180.0) * h / w) * 180.0 / std::acos(-1.0);
    scene.metadata().set(hdr::kMetaView, "-vtv -vh 60 -vv " + std::to_string(vv));
    if (!scene_out.empty()) {
        auto wr = hdr::io::write_rgbe(scene_out, scene);
        if (!wr.ok()) {
            std::fprintf(stderr, "%s\n", wr.error().to_string().c_str());
        }
        std::filesystem::remove_all(g_dir);
        return wr.ok() ? 0 : 1;
    }
    if (input.empty()) {
        if (auto wr = hdr::io::write_rgbe(g_input, scene); !wr.ok()) {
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
    }
    scene = hdr::Image();

    std::printf("load average before: %s\n", load_average().c_str());
    if (pcond_only) {
        compare_with_pcond(radiance_bin, rounds, true);
        if (plain) {
            compare_with_pcond(radiance_bin, rounds, false);
        }
        std::printf("load average at the end: %s\n", load_average().c_str());
        std::filesystem::remove_all(g_dir);
        return 0;
    }
    benchmark::RegisterBenchmark("ours/ward_human/file_to_file", BM_Ours_WardHuman)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(5);
    benchmark::RegisterBenchmark("ours/ward_human/streamed", BM_Ours_WardHumanStreamed)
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
        const Timing& st = g_times["streamed"];
        if (st.n > 0) {
            std::printf("ours streamed (bands, same PNG bytes): mean %.3f s wall, %.3f s CPU\n",
                        mean(st, false),
                        mean(st, true));
        }
        const Timing& cli = g_times["cli"];
        if (cli.n > 0) {
            std::printf(
                "tone-map process (same job, whole process): mean %.3f s wall, %.3f s CPU\n",
                mean(cli, false),
                mean(cli, true));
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
    compare_with_pcond(radiance_bin, rounds, true);
    if (plain) {
        compare_with_pcond(radiance_bin, rounds, false);
    }
    std::printf("load average at the end: %s\n", load_average().c_str());
    std::filesystem::remove_all(g_dir);
    return 0;
}
