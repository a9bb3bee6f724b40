// SPDX-License-Identifier: MIT
#include "hdr/media/medium_kind.h"

#include <array>

namespace hdr::media {
namespace {

constexpr std::array<MediumKind, 3> kKinds = {
    MediumKind::kMilk, MediumKind::kWater, MediumKind::kIce};

}  // namespace

const char* to_string(MediumKind kind) {
    switch (kind) {
        case MediumKind::kMilk:
            return "milk";
        case MediumKind::kWater:
            return "water";
        case MediumKind::kIce:
            return "ice";
    }
    return "?";
}

std::string medium_kind_names() {
    std::string names;
    for (MediumKind k : kKinds) {
        names += (names.empty() ? "" : ", ") + std::string(to_string(k));
    }
    return names;
}

Result<MediumKind> parse_medium_kind(std::string_view name) {
    for (MediumKind k : kKinds) {
        if (name == to_string(k)) {
            return k;
        }
    }
    return make_error(
        ErrorCode::kInvalidArgument,
        "",
        "unknown medium '" + std::string(name) + "' (valid: " + medium_kind_names() + ")");
}

}  // namespace hdr::media
