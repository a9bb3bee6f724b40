// SPDX-License-Identifier: MIT
#include "hdr/response/response_curve.h"

#include <cmath>
#include <string>

namespace hdr::response {

ResponseCurve ResponseCurve::linear(int levels) {
    HDR_CHECK(levels >= 2);
    ResponseCurve c;
    c.levels = levels;
    const double zmax = levels - 1;
    for (auto& ch : c.g) {
        ch.resize(static_cast<size_t>(levels));
        ch[0] = std::log(0.5 / zmax);
        for (int z = 1; z < levels; ++z) {
            ch[static_cast<size_t>(z)] = std::log(z / zmax);
        }
    }
    return c;
}

Result<void> ResponseCurve::validate() const {
    if (levels < 2) {
        return make_error(ErrorCode::kInvalidData, "", "response has fewer than 2 levels");
    }
    for (int c = 0; c < 3; ++c) {
        if (g[static_cast<size_t>(c)].size() != static_cast<size_t>(levels)) {
            return make_error(ErrorCode::kInvalidData,
                              "",
                              "response channel " + std::to_string(c) + " has " +
                                  std::to_string(g[static_cast<size_t>(c)].size()) +
                                  " entries, expected " + std::to_string(levels));
        }
        for (double v : g[static_cast<size_t>(c)]) {
            if (!std::isfinite(v)) {
                return make_error(ErrorCode::kInvalidData, "", "response has a non-finite value");
            }
        }
    }
    return {};
}

}  // namespace hdr::response
