// SPDX-License-Identifier: MIT
#pragma once

// Helpers shared by the test binaries: data paths and a per-test temporary directory.

#include <filesystem>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "hdr/core/error.h"
#include "hdr/core/image.h"

namespace hdr::test {

/// True in an AddressSanitizer build (scripts/test's sanitizer stage, -DHDR_SANITIZE=ON): slow
/// tests use it to run a reduced-size case there (each says how).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitizerBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitizerBuild = true;
#else
inline constexpr bool kSanitizerBuild = false;
#endif
#else
inline constexpr bool kSanitizerBuild = false;
#endif

/// Absolute path of `rel` under ../shared/data (the project's shared test data). Fails the
/// calling test (via ADD_FAILURE) when the file does not exist.
std::string shared_data(const std::string& rel);

/// Absolute path of `rel` under tests/data.
std::string test_data(const std::string& rel);

/// Absolute path of `rel` under the source tree.
std::string source_path(const std::string& rel);

/// A fresh directory for one test, removed on destruction.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return path_; }

    /// path() / name, as a string.
    std::string file(const std::string& name) const { return (path_ / name).string(); }

    /// Number of entries in the directory (to check that no stray temporaries were left).
    size_t entry_count() const;

private:
    std::filesystem::path path_;
};

/// Asserts that `r` failed with `code` and that its message names `path` (and contains
/// `fragment`, when given): the contract of every reader's bad-input errors.
template <typename T>
void expect_error(const Result<T>& r,
                  ErrorCode code,
                  const std::string& path,
                  const std::string& fragment = "") {
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error().code, code) << r.error();
    EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error();
    if (!fragment.empty()) {
        EXPECT_NE(r.error().message.find(fragment), std::string::npos) << r.error();
    }
}

/// Largest absolute difference between two images of the same shape (inf if shapes differ).
/// Equal samples (equal infinities too) differ by 0; a NaN in either image (even facing a
/// NaN) makes the result NaN, and an infinity facing a different value makes it inf, so a
/// tolerance check `EXPECT_LE(max_abs_diff(a, b), tol)` fails on either.
double max_abs_diff(const Image& a, const Image& b);

/// Largest relative difference |a-b| / max(|a|, |b|, floor); NaN and inf as for max_abs_diff.
double max_rel_diff(const Image& a, const Image& b, double floor = 1e-6);

/// A command-line tool's run: its exit code (-1 if it did not exit normally) and what it
/// printed (stdout and stderr together).
struct CliRun {
    int code = -1;
    std::string out;
};

/// Runs `exe args` through the shell (so `args` may hold quotes and redirections) and
/// collects its output.
CliRun run_tool(const std::string& exe, const std::string& args);

/// A command line a tool must refuse as a usage error, and words its message must hold.
struct UsageCase {
    std::string args, message;
};

/// Runs `exe` with each case's arguments (run_tool) and expects exit code 1 and the case's
/// message in what it printed.
void expect_usage_errors(const std::string& exe, std::span<const UsageCase> cases);

}  // namespace hdr::test
