// SPDX-License-Identifier: MIT
// Mie solver speed: hdr::mie::MieSolver against a textbook BHMIE-style implementation (Bohren
// & Huffman Appendix A structure: std::complex throughout, D_n stored from N_start, upward
// ψ/χ) in the same process, and a size-distribution integral on one vs two threads.
//
// Prints µs per sphere and the ratios. scattnlay (not packaged for Debian, so not run here)
// is quoted in issue 6 at ~20–30 µs per sphere for the same workload on this kind of machine.
//
//   ./build/bench/bench_mie            (~20 s; best of 5 repetitions per measurement)

#include <chrono>
#include <complex>
#include <cstdio>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "hdr/mie/bulk.h"
#include "hdr/mie/sphere.h"

namespace {

using Complex = std::complex<double>;

// The peer: BHMIE's algorithm (B&H 1983, Appendix A) in double precision, efficiencies and g.
struct Bhmie {
    std::vector<Complex> d;
    double qext = 0, qsca = 0, g = 0;

    void run(Complex m, double x) {
        const int nstop = static_cast<int>(x + 4.3 * std::cbrt(x) + 2.0);
        const Complex mx = m * x;
        const int nmx = static_cast<int>(std::max<double>(nstop, std::abs(mx))) + 15;
        d.assign(static_cast<size_t>(nmx) + 1, Complex(0.0, 0.0));
        for (int n = nmx; n >= 1; --n) {
            const Complex nz = static_cast<double>(n) / mx;
            d[static_cast<size_t>(n - 1)] = nz - 1.0 / (d[static_cast<size_t>(n)] + nz);
        }
        double psi0 = std::cos(x), psi1 = std::sin(x);
        double chi0 = -std::sin(x), chi1 = std::cos(x);
        Complex xi1(psi1, -chi1);
        Complex an1, bn1;
        double sext = 0, ssca = 0, sg = 0;
        for (int n = 1; n <= nstop; ++n) {
            const double dn = n;
            const double psi = (2.0 * dn - 1.0) * psi1 / x - psi0;
            const double chi = (2.0 * dn - 1.0) * chi1 / x - chi0;
            const Complex xi(psi, -chi);
            const Complex dd = d[static_cast<size_t>(n)];
            const Complex an = ((dd / m + dn / x) * psi - psi1) / ((dd / m + dn / x) * xi - xi1);
            const Complex bn = ((m * dd + dn / x) * psi - psi1) / ((m * dd + dn / x) * xi - xi1);
            sext += (2.0 * dn + 1.0) * (an.real() + bn.real());
            ssca += (2.0 * dn + 1.0) * (std::norm(an) + std::norm(bn));
            if (n > 1) {
                sg += (dn - 1.0) * (dn + 1.0) / dn *
                      (an1 * std::conj(an) + bn1 * std::conj(bn)).real();
            }
            sg += (2.0 * dn + 1.0) / (dn * (dn + 1.0)) * (an * std::conj(bn)).real();
            an1 = an;
            bn1 = bn;
            psi0 = psi1;
            psi1 = psi;
            chi0 = chi1;
            chi1 = chi;
            xi1 = Complex(psi1, -chi1);
        }
        qext = 2.0 / (x * x) * sext;
        qsca = 2.0 / (x * x) * ssca;
        g = 4.0 / (x * x) * sg / qsca;
    }
};

// Best of `reps` wall-clock runs of fn, seconds.
double best_of(int reps, const std::function<void()>& fn) {
    double best = 1e300;
    for (int r = 0; r < reps; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        fn();
        const auto t1 = std::chrono::steady_clock::now();
        best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
    }
    return best;
}

volatile double g_sink = 0.0;

}  // namespace

int main(int argc, char** argv) {
    // --smoke: one repetition of 200 spheres, for the CTest bench.smoke.bench_mie.
    const bool smoke = argc > 1 && std::string(argv[1]) == "--smoke";
    const int reps = smoke ? 1 : 5;
    const int kSpheres = smoke ? 200 : 10000;
    std::vector<double> xs(kSpheres);
    for (int i = 0; i < kSpheres; ++i) {
        xs[static_cast<size_t>(i)] = 0.1 + (100.0 - 0.1) * i / (kSpheres - 1);
    }
    std::printf("Mie efficiencies + g, %d size parameters uniform in [0.1, 100] (best of 5)\n",
                kSpheres);
    std::printf(
        "%-16s %14s %14s %8s %14s\n", "m", "hdr us/sphere", "BHMIE us/sph", "ratio", "max |dQsca|");
    for (Complex m : {Complex(1.33, 0.0), Complex(1.46, 0.001)}) {
        hdr::mie::MieSolver solver;
        Bhmie peer;
        const double t_ours = best_of(reps, [&] {
            double acc = 0.0;
            for (double x : xs) {
                if (solver.solve(m, x).ok()) {
                    const auto q = solver.efficiencies();
                    acc += q.q_sca + q.g;
                }
            }
            g_sink = acc;
        });
        const double t_peer = best_of(reps, [&] {
            double acc = 0.0;
            for (double x : xs) {
                peer.run(m, x);
                acc += peer.qsca + peer.g;
            }
            g_sink = acc;
        });
        double max_diff = 0.0;
        for (size_t i = 0; i < xs.size(); i += 97) {
            (void)solver.solve(m, xs[i]);
            peer.run(m, xs[i]);
            max_diff = std::max(max_diff, std::abs(solver.efficiencies().q_sca - peer.qsca));
        }
        std::printf("%-16s %14.3f %14.3f %7.2fx %14.2e\n",
                    (std::to_string(m.real()).substr(0, 4) + "+" +
                     std::to_string(m.imag()).substr(0, 5) + "i")
                        .c_str(),
                    t_ours / kSpheres * 1e6,
                    t_peer / kSpheres * 1e6,
                    t_peer / t_ours,
                    max_diff);
    }

    std::printf("\nOne sphere at x = 1e4:\n");
    for (Complex m : {Complex(1.33, 0.0), Complex(1.46, 0.001), Complex(10.0, 10.0)}) {
        hdr::mie::MieSolver solver;
        Bhmie peer;
        const double t_ours = best_of(reps, [&] { (void)solver.solve(m, 1e4); });
        const double t_peer = best_of(reps, [&] { peer.run(m, 1e4); });
        std::printf("  m = %5.2f%+.3fi   hdr %8.1f us   BHMIE %8.1f us   ratio %.2fx\n",
                    m.real(),
                    m.imag(),
                    t_ours * 1e6,
                    t_peer * 1e6,
                    t_peer / t_ours);
    }

    // A milk-fat-like distribution integral (log-normal r_vs = 0.475 µm, c_s = 0.285 µm) at
    // 450 nm, one vs two threads.
    auto size = hdr::mie::SizeDistribution::log_normal_vs(0.475, 0.285);
    hdr::mie::ParticleType fat;
    fat.name = "fat";
    fat.n_particle = hdr::mie::ComplexSpectrum::constant({1.462, 4.7e-6});
    fat.size = *size;
    fat.concentration = hdr::mie::Concentration::volume_fraction(0.039399);
    const auto host = hdr::mie::ComplexSpectrum::constant({1.333, 0.0});
    std::printf("\nSize-distribution integral (milk fat, 450 nm, default quadrature):\n");
    double t1 = 0, t2 = 0;
    int nodes = 0;
    for (int threads : {1, 2}) {
        hdr::mie::BulkOptions o;
        o.threads = threads;
        const std::clock_t c0 = std::clock();
        const auto w0 = std::chrono::steady_clock::now();
        const double t = best_of(reps, [&] {
            auto b = hdr::mie::compute_bulk(host, {&fat, 1}, 0.45, o);
            g_sink = b.ok() ? b->sigma_s : 0.0;
            nodes = b.ok() ? b->species[0].n_nodes : 0;
        });
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        (threads == 1 ? t1 : t2) = t;
        // cpu/wall ≈ number of cores actually running this process (≤ 2; lower under load).
        std::printf("  %d thread(s): %8.2f ms (%d radius nodes, %.2f us per node), cpu/wall %.2f\n",
                    threads,
                    t * 1e3,
                    nodes,
                    t / nodes * 1e6,
                    cpu / wall);
    }
    std::printf(
        "  speed-up with 2 threads: %.2fx (check `uptime`: on a loaded machine the\n"
        "  second core is not free and the speed-up tends to 1)\n",
        t1 / t2);
    return 0;
}
