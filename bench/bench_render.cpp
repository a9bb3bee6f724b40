// SPDX-License-Identifier: MIT
// Throughput of the medium renderer on the milk-glass scene (whole milk, 3.5 % fat, under the
// built-in sky): path vertices per second per core, mean path length, and the 2-thread /
// 1-thread scaling ratio. There is no third-party peer for this renderer in our dependencies,
// so the ratios printed are (a) against the target of 3 M vertices/s per core and (b)
// 2 threads against 1. Rates are given per wall-clock second and per CPU second of the process
// (the latter is meaningful on a loaded, shared machine).
//
//   ./build/bench/bench_render [--benchmark_min_time=2]

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>

#include <benchmark/benchmark.h>
#include <unistd.h>

#include "hdr/media/milk.h"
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
    std::vector<float> l, s, a, g;
    for (size_t i = 0; i < p->wavelengths_nm.size(); ++i) {
        l.push_back(static_cast<float>(p->wavelengths_nm[i]));
        s.push_back(static_cast<float>(p->sigma_s_per_mm[i]));
        a.push_back(static_cast<float>(p->sigma_a_per_mm[i]));
        g.push_back(static_cast<float>(p->g[i]));
    }
    auto m = mie ? hdr::render::Medium::create_mie(l, s, a, p->phase)
                 : hdr::render::Medium::create_hg(l, s, a, g);
    return std::make_shared<const hdr::render::Medium>(std::move(*m));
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

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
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
    return 0;
}
