// SPDX-License-Identifier: MIT
#pragma once

// Helpers shared by the libhdr command-line tools (static library hdr_cli). CLI helpers only:
// anything with pixel maths or file formats belongs in libhdr.

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/io/stack_file.h"

namespace hdr::cli {

/// Exit codes shared by every tool (documented in README.md).
enum ExitCode : int {
    kExitOk = 0,
    kExitUsage = 1,      ///< bad command line
    kExitInput = 2,      ///< unreadable or invalid input, or an output that cannot be written
    kExitAlgorithm = 3,  ///< the algorithm failed (e.g. did not converge)
};

/// Maps a library error to the exit code a CLI returns.
int exit_code_for(const Error& e);

/// Prints "tool: error: message" on stderr and returns the matching exit code.
int report_error(const std::string& tool, const Error& e);

/// Sets up the app: name, description, a `--version` flag printing the library version, and
/// the SIGINT/SIGTERM/SIGHUP handler that removes temporary files (common/interrupt.h).
void init_app(CLI::App& app, const std::string& tool);

/// Parses argv; on failure prints CLI11's message and returns its exit code (0 for --help,
/// kExitUsage otherwise) in `*exit_code` and false.
bool parse(CLI::App& app, int argc, char** argv, int* exit_code);

/// Rejects the use of an input path as the output path (never overwrite an input).
Result<void> check_not_input(const std::string& output, const std::vector<std::string>& inputs);

/// A name -> value table that rejects unknown names and lists the valid ones.
template <typename E>
class EnumTable {
public:
    EnumTable(std::string what, std::vector<std::pair<std::string, E>> entries)
        : what_(std::move(what)), entries_(std::move(entries)) {}

    Result<E> lookup(const std::string& name) const {
        for (const auto& [n, v] : entries_) {
            if (n == name) {
                return v;
            }
        }
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "unknown " + what_ + " '" + name + "' (valid: " + names() + ")");
    }

    std::string names() const {
        std::string s;
        for (const auto& e : entries_) {
            s += (s.empty() ? "" : ", ") + e.first;
        }
        return s;
    }

private:
    std::string what_;
    std::vector<std::pair<std::string, E>> entries_;
};

/// A progress line on stderr: "\r<label> 42%" on a terminal (at most 10 updates a second),
/// a few plain lines ("<label> 25%") otherwise, nothing when quiet. Thread-safe.
class ProgressPrinter {
public:
    ProgressPrinter(std::string label, bool quiet);
    ~ProgressPrinter();
    /// The callback to hand to libhdr.
    ProgressFn callback();
    void update(double fraction);
    void finish();

private:
    std::string label_;
    bool quiet_;
    bool tty_;
    bool finished_ = false;
    int last_percent_ = -1;
    std::chrono::steady_clock::time_point last_print_{};
    std::mutex mutex_;
};

/// Progress of a multi-stage library call (a `void(stage, fraction)` callback, e.g.
/// hdr::StageProgressFn): one ProgressPrinter line per stage, labelled with the stage name.
class StageProgress {
public:
    explicit StageProgress(bool quiet) : quiet_(quiet) {}

    std::function<void(std::string_view, double)> callback();
    void finish();

private:
    bool quiet_;
    std::string stage_;
    std::unique_ptr<ProgressPrinter> printer_;
    std::mutex mutex_;
};

/// A failed job of a tool: the exit code to return and the error to print.
struct Failure {
    int exit_code;
    Error error;
};

using Outcome = std::optional<Failure>;  ///< nullopt: success

/// Batch mode over a manifest (io/stack_file.h): runs `job` for the entries of shard `shard`
/// ("I/N"; empty means all), skipping entries whose output already exists (a rerun resumes),
/// prints each failure with its manifest line and a summary (unless quiet), and returns the
/// first failure's exit code (kExitOk when all succeeded). Other entries still run after a
/// failure. The shard's output directories are created first (common/outputs.h).
int run_manifest(const std::string& tool,
                 const std::string& manifest,
                 const std::string& shard,
                 bool quiet,
                 const std::function<Outcome(const io::ManifestEntry&)>& job);

}  // namespace hdr::cli
