// SPDX-License-Identifier: MIT
#include "common/outputs.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <unistd.h>

namespace hdr::cli {
namespace {

namespace fs = std::filesystem;

/// The file a path names, for comparisons: absolute, with symbolic links and ".." resolved as
/// far as the path exists (weakly_canonical), so that it works for files not written yet.
fs::path identity(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
    return ec ? fs::absolute(path).lexically_normal() : p;
}

/// The directory a file would be created in: "." for a bare name.
fs::path directory_of(const std::string& path) {
    const fs::path parent = fs::path(path).parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

Result<void> check_outputs(const std::vector<OutputFile>& outputs,
                           const std::vector<std::string>& inputs) {
    std::vector<fs::path> input_ids;
    for (const std::string& in : inputs) {
        input_ids.push_back(identity(in));
    }
    for (size_t k = 0; k < outputs.size(); ++k) {
        const OutputFile& out = outputs[k];
        if (out.path.empty()) {
            continue;
        }
        const fs::path id = identity(out.path);
        for (const fs::path& in : input_ids) {
            if (in == id) {
                return make_error(
                    ErrorCode::kInvalidArgument, out.path, "output would overwrite an input file");
            }
        }
        for (size_t j = 0; j < k; ++j) {
            if (!outputs[j].path.empty() && identity(outputs[j].path) == id) {
                return make_error(ErrorCode::kInvalidArgument,
                                  out.path,
                                  outputs[j].flag + " and " + out.flag +
                                      " name the same file (one would replace the other)");
            }
        }
        std::error_code ec;
        if (fs::is_directory(out.path, ec)) {
            return make_error(ErrorCode::kIoError, out.path, "is a directory, not a file name");
        }
        const fs::path dir = directory_of(out.path);
        if (!fs::exists(dir, ec)) {
            return make_error(ErrorCode::kIoError,
                              out.path,
                              "directory '" + dir.string() + "' does not exist (create it first)");
        }
        if (!fs::is_directory(dir, ec)) {
            return make_error(
                ErrorCode::kIoError, out.path, "'" + dir.string() + "' is not a directory");
        }
        // The file is written beside the target and renamed over it: the directory must take
        // new entries (write and search permission), whatever the target's own mode.
        if (::access(dir.c_str(), W_OK | X_OK) != 0) {
            return make_error(
                ErrorCode::kIoError,
                out.path,
                "cannot write in directory '" + dir.string() + "': " + std::strerror(errno));
        }
    }
    return {};
}

Result<void> create_output_directories(const std::string& manifest,
                                       const std::vector<io::ManifestEntry>& entries) {
    for (const io::ManifestEntry& e : entries) {
        const fs::path dir = directory_of(e.output);
        std::error_code ec;
        if (fs::is_directory(dir, ec)) {
            continue;
        }
        fs::create_directories(dir, ec);
        if (ec) {
            return make_error(ErrorCode::kIoError,
                              manifest + ":" + std::to_string(e.line),
                              "cannot create directory '" + dir.string() + "' for " + e.output +
                                  ": " + ec.message());
        }
    }
    return {};
}

}  // namespace hdr::cli
