// SPDX-License-Identifier: MIT
#pragma once

// Internal to the merge module: reading a response curve (or any per-level table) at a code of
// a different depth, and making it non-decreasing. Shared by merge.cpp and refine.cpp.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace hdr::merge::detail {

/// table at code z of a scale with `frame_levels` codes, when the table has a different number
/// of levels (16-bit frames and a 1024-level response; refine.cpp's fit levels): linear
/// interpolation between the two nearest table entries at z·(size − 1)/(frame_levels − 1),
/// which is what a smooth curve implies. Exact when the sizes match.
inline double g_at(const std::vector<double>& table, int z, int frame_levels) {
    const int rl = static_cast<int>(table.size());
    if (rl == frame_levels) {
        return table[static_cast<size_t>(z)];
    }
    const double u = static_cast<double>(z) * (rl - 1) / (frame_levels - 1);
    const int i0 = std::min(static_cast<int>(u), rl - 2);
    const double t = u - i0;
    return (1.0 - t) * table[static_cast<size_t>(i0)] + t * table[static_cast<size_t>(i0) + 1];
}

/// g made non-decreasing (its running maximum): a recovered g may wiggle, and inverting it
/// (re-exposure, refinement) needs it monotone.
inline std::vector<double> running_max(std::vector<double> g) {
    for (size_t z = 1; z < g.size(); ++z) {
        g[z] = std::max(g[z], g[z - 1]);
    }
    return g;
}

}  // namespace hdr::merge::detail
