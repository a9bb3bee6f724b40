// SPDX-License-Identifier: MIT
#pragma once

// Private to libhdr/src/mie: the argument-error and number-formatting helpers its validators
// share.

#include <string>

#include "hdr/core/error.h"
#include "hdr/core/format.h"

namespace hdr::mie::detail {

inline Error bad(const std::string& what) {
    return make_error(ErrorCode::kInvalidArgument, "", what);
}

/// A number for a message: 9 significant digits.
inline std::string num(double v) {
    return format_number(v, 9);
}

}  // namespace hdr::mie::detail
