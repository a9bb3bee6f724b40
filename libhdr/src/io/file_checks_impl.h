// SPDX-License-Identifier: MIT
#pragma once

// Private to libhdr/src/io: the checks every reader makes before opening a path, so that a
// missing file or a directory gets the same message from every format.

#include <filesystem>
#include <string>

#include "hdr/core/error.h"

namespace hdr::io::detail {

/// kIoError "cannot open: no such file" or "is a directory"; ok for anything else that exists.
inline Result<void> check_openable(const std::string& path) {
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(st)) {
        return make_error(ErrorCode::kIoError, path, "cannot open: no such file");
    }
    if (std::filesystem::is_directory(st)) {
        return make_error(ErrorCode::kIoError, path, "is a directory");
    }
    return {};
}

}  // namespace hdr::io::detail
