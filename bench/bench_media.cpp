// SPDX-License-Identifier: MIT
// Media from particle composition (hdr::media): time of one medium's full spectrum
// (17 wavelengths, 375-775 nm, all particle types) on one thread, and the peer: the same milk
// through Frisvad et al.'s original discretisation (fat on fixed 0.05 um radius bins over
// 0.005-10 um, casein on 1 nm bins; media-models.md) fed to the same hdr::mie solver, with the
// ratio and the largest sigma_s difference between the two.
//
//   ./build/bench/bench_media          (~10-20 s; best of 5 repetitions per measurement)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "hdr/media/ice.h"
#include "hdr/media/materials.h"
#include "hdr/media/milk.h"
#include "hdr/media/natural_water.h"
#include "hdr/mie/bulk.h"

namespace {

double best_of(int reps, const std::function<void()>& f) {
    double best = 1e30;
    for (int i = 0; i < reps; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        const auto t1 = std::chrono::steady_clock::now();
        best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
    }
    return best;
}

hdr::media::MediumOptions one_thread() {
    hdr::media::MediumOptions o;
    o.threads = 1;
    return o;
}

// Frisvad's discretisation of the fat: log-normal pdf (r_vs, c_s) evaluated at the centres
// of 0.05 um bins on [0.005, 10] um, volume-normalised (BinWeight::kVolume).
hdr::mie::SizeDistribution frisvad_fat_bins(double r_vs, double c_s) {
    const double beta2 = std::log(c_s * c_s / (r_vs * r_vs) + 1.0);
    const double alpha = std::log(r_vs) - 0.5 * beta2;
    const double beta = std::sqrt(beta2);
    std::vector<double> r, w;
    for (double x = 0.005 + 0.025; x < 10.0; x += 0.05) {
        const double z = (std::log(x) - alpha) / beta;
        const double p = std::exp(-0.5 * z * z) / (x * beta * std::sqrt(2.0 * M_PI));
        if (p > 0.0) {
            r.push_back(x);
            w.push_back(p);
        }
    }
    return *hdr::mie::SizeDistribution::discrete(r, w, hdr::mie::BinWeight::kVolume);
}

}  // namespace

int main(int argc, char** argv) {
    // --smoke: one repetition, for the CTest bench.smoke.bench_media.
    const int kReps = argc > 1 && std::string(argv[1]) == "--smoke" ? 1 : 5;
    hdr::media::MilkParams milk;  // 3.5 % fat, 3.4 % protein
    milk.homogenization_mpa = 20.0;
    const hdr::media::MediumOptions opt = one_thread();

    std::printf("hdr::media, one thread, 17 wavelengths 375-775 nm (best of %d)\n", kReps);
    hdr::media::OpticalProperties ours;
    const double t_milk = best_of(kReps, [&] { ours = *hdr::media::compute_milk(milk, opt); });
    std::printf("  milk 3.5%% fat, 3.4%% protein, 20 MPa (fat + casein)   %8.1f ms\n",
                t_milk * 1e3);

    hdr::media::MilkParams skim = milk;
    skim.fat_weight_percent = 0.1;
    const double t_skim = best_of(kReps, [&] { (void)hdr::media::compute_milk(skim, opt); });
    std::printf("  skim milk 0.1%% fat                                   %8.1f ms\n", t_skim * 1e3);

    hdr::media::WaterParams water;
    water.mineral_volume_fraction = 1e-6;
    water.algae_volume_fraction = 1e-6;
    const double t_water = best_of(kReps, [&] { (void)hdr::media::compute_water(water, opt); });
    std::printf("  water 35 ppt, minerals + algae 1e-6                  %8.1f ms\n", t_water * 1e3);

    hdr::media::IceParams ice;  // -5 C, 4 ppt, 0.9 g/cm^3
    const double t_ice = best_of(kReps, [&] { (void)hdr::media::compute_ice(ice, opt); });
    std::printf("  ice -5 C, 4 ppt, 0.9 g/cm^3 (bubbles + brine)        %8.1f ms\n", t_ice * 1e3);

    hdr::media::MediumOptions with_phase = opt;
    with_phase.phase_tables = true;
    const double t_phase = best_of(2, [&] { (void)hdr::media::compute_milk(milk, with_phase); });
    std::printf("  milk + 17 phase tables (%d angles)                  %8.1f ms\n",
                with_phase.phase.n_angles,
                t_phase * 1e3);

    // The peer: the same milk with Frisvad's fixed-bin discretisation of the fat.
    const auto comp = *hdr::media::milk_composition(milk);
    const auto host = *hdr::media::milk_host(milk);
    std::vector<double> wl_um;
    std::vector<std::complex<double>> n_fat;
    for (int i = 0; i < 17; ++i) {
        wl_um.push_back((375.0 + 25.0 * i) * 1e-3);
        n_fat.push_back(*hdr::media::milk_fat_index(375.0 + 25.0 * i));
    }
    std::vector<hdr::mie::ParticleType> types(2);
    types[0].name = "fat";
    types[0].n_particle = *hdr::mie::ComplexSpectrum::table(wl_um, n_fat);
    types[0].size = frisvad_fat_bins(comp.fat_r_vs_um, comp.fat_c_s_um);
    types[0].concentration = hdr::mie::Concentration::volume_fraction(comp.fat_volume_fraction);
    {
        // Casein as hdr::media builds it (1 nm bins, bounded log-normal in t).
        const double t_vs = 43.0 / (150.0 - 43.0);
        const double beta2 = std::log(0.23 * 0.23 / (t_vs * t_vs) + 1.0);
        const double alpha = std::log(t_vs) - 0.5 * beta2;
        std::vector<double> r, w;
        for (double x = 0.5; x < 150.0; x += 1.0) {
            const double t = x / (150.0 - x);
            const double z = (std::log(t) - alpha) / std::sqrt(beta2);
            r.push_back(x * 1e-3);
            w.push_back(std::exp(-0.5 * z * z) / (t * std::sqrt(2.0 * M_PI * beta2)));
        }
        types[1].name = "casein";
        types[1].n_particle = hdr::mie::ComplexSpectrum::constant({hdr::media::kCaseinIndex, 0.0});
        types[1].size = *hdr::mie::SizeDistribution::discrete(r, w, hdr::mie::BinWeight::kVolume);
        types[1].concentration =
            hdr::mie::Concentration::volume_fraction(comp.casein_volume_fraction);
    }
    hdr::mie::BulkOptions bulk;
    bulk.threads = 1;
    std::vector<double> peer_sigma_s;
    const double t_peer = best_of(kReps, [&] {
        peer_sigma_s.clear();
        for (double wl : wl_um) {
            peer_sigma_s.push_back(hdr::mie::compute_bulk(host, types, wl, bulk)->sigma_s);
        }
    });
    double max_diff = 0.0;
    for (size_t i = 0; i < peer_sigma_s.size(); ++i) {
        max_diff = std::max(max_diff, std::abs(ours.sigma_s_per_mm[i] / peer_sigma_s[i] - 1.0));
    }
    std::printf("\npeer: Frisvad's fixed 0.05 um fat bins, same solver     %8.1f ms\n",
                t_peer * 1e3);
    std::printf("ratio peer / hdr::media (milk)                          %8.2fx\n",
                t_peer / t_milk);
    std::printf("largest sigma_s difference, hdr::media vs fixed bins    %8.3f %%\n",
                max_diff * 100.0);
    return 0;
}
