// SPDX-License-Identifier: MIT
// mie-props: Lorenz–Mie properties of one sphere (and, via further modes, of media).
//
//   mie-props --m RE[+-]IMi --x X [--angles A1,A2,...] [--json]
//   mie-props --n-medium N[+-]Ki --n-particle N[+-]Ki --radius-um R --wavelength-nm L [--json]
//   mie-props --medium milk|water|ice [composition flags] [--json]   (medium_mode.cpp)
//
// Indices use m = n + iκ with κ ≥ 0 absorbing (Bohren & Huffman); S1/S2 are B&H's.

#include <iostream>

#include "common/cli.h"
#include "common/options.h"
#include "common/resources.h"
#include "modes.h"

int main(int argc, char** argv) {
    CLI::App app{
        "Lorenz-Mie scattering properties (hdr::mie). Indices are n+ki with k >= 0 absorbing "
        "(Bohren & Huffman convention; codes using n-ki, e.g. MIEV0/miepython, give conjugate "
        "S1/S2). JSON keys: x, x_im, m [re, im], n_terms, qext, qsca, qabs, qback, g, angles "
        "[{deg, s1 [re, im], s2 [re, im]}]; the physical form adds csca, cext, cabs (um^2)."};
    hdr::cli::init_app(app, "mie-props");

    std::vector<std::unique_ptr<mie_props::Mode>> modes;
    modes.push_back(mie_props::make_size_parameter_mode());
    modes.push_back(mie_props::make_physical_mode());
    modes.push_back(mie_props::make_medium_mode());

    mie_props::CommonArgs common;
    app.add_flag("--json", common.json, "print JSON instead of a table");
    app.add_option("--angles",
                   common.angles_deg,
                   "scattering angles in degrees, in [0, 180], for S1/S2 (comma separated)")
        ->delimiter(',');
    hdr::cli::add_quiet_flag(app, &common.quiet);
    hdr::cli::add_threads_option(app, &common.threads);
    for (auto& mode : modes) {
        mode->add_options(app);
    }

    int rc = 0;
    if (!hdr::cli::parse(app, argc, argv, &rc)) {
        return rc;
    }
    mie_props::Mode* chosen = nullptr;
    int n_selected = 0;
    for (auto& mode : modes) {
        if (mode->selected()) {
            chosen = mode.get();
            ++n_selected;
        }
    }
    if (n_selected != 1) {
        std::cerr << "mie-props: error: " << (n_selected == 0 ? "no" : "more than one")
                  << " form selected; use one of:\n";
        for (auto& mode : modes) {
            std::cerr << "  mie-props " << mode->usage() << "\n";
        }
        return hdr::cli::kExitUsage;
    }
    const hdr::cli::ThreadLimit threads("mie-props", common.threads, common.quiet);
    common.threads = threads.threads();
    return chosen->run(common);
}
