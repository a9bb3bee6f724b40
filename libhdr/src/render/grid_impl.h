// SPDX-License-Identifier: MIT
// Private to render: where a wavelength falls on a medium's (or a profile's) increasing grid.
#pragma once

#include <algorithm>
#include <span>

namespace hdr::render::detail {

/// The lower grid index `*k` and the weight `*t` of the upper one for linear interpolation at
/// `x` on the increasing `grid` (size >= 1), clamped to the grid's ends: below the first point
/// (or with one point) k = 0, t = 0; above the last k = n - 2, t = 1.
inline void locate_on_grid(std::span<const float> grid, float x, int* k, float* t) {
    const int n = static_cast<int>(grid.size());
    if (n == 1 || x <= grid.front()) {
        *k = 0;
        *t = 0.0f;
        return;
    }
    if (x >= grid.back()) {
        *k = n - 2;
        *t = 1.0f;
        return;
    }
    int i = static_cast<int>(std::upper_bound(grid.begin(), grid.end(), x) - grid.begin()) - 1;
    i = std::clamp(i, 0, n - 2);
    *k = i;
    *t = (x - grid[i]) / (grid[i + 1] - grid[i]);
}

}  // namespace hdr::render::detail
