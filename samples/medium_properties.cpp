// SPDX-License-Identifier: MIT
// A medium's optical properties from its composition: whole and skim milk through Lorenz-Mie
// theory (Frisvad, Christensen & Jensen 2007), spectral and as RGB averages for a renderer,
// with the per-wavelength phase tables a path tracer samples.
// Usage: sample_medium_properties (prints to stdout)
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hdr/media/milk.h"

int main() {
    for (double fat : {3.5, 0.1}) {
        hdr::media::MilkParams milk;  // protein 3.4 g / 100 g, Frisvad's default globule sizes
        milk.fat_weight_percent = fat;
        milk.homogenization_mpa = 20.0;
        hdr::media::MediumOptions options;  // 375..775 nm in 25 nm steps
        options.phase_tables = true;
        hdr::Result<hdr::media::OpticalProperties> p = hdr::media::compute_milk(milk, options);
        if (!p.ok()) {
            std::fprintf(stderr, "%s\n", p.error().message.c_str());
            return 3;
        }
        std::printf("milk %.1f%% fat: sigma_s (1/mm) R %.3g G %.3g B %.3g, g %.3f %.3f %.3f\n",
                    fat,
                    p->rgb_sigma_s[0],
                    p->rgb_sigma_s[1],
                    p->rgb_sigma_s[2],
                    p->rgb_g[0],
                    p->rgb_g[1],
                    p->rgb_g[2]);
        // The renderer takes one phase table per wavelength; check it matches the bulk g.
        const size_t mid = p->wavelengths_nm.size() / 2;
        const auto& table = p->phase[mid];
        std::printf("  at %.0f nm: g(table) %.4f vs g %.4f\n",
                    p->wavelengths_nm[mid],
                    table.g(),
                    p->g[mid]);
        if (std::abs(table.g() - p->g[mid]) > 0.01 * std::max(0.05, std::abs(p->g[mid]))) {
            return 3;
        }
    }
    return 0;
}
