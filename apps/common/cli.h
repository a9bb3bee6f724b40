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

/// Parses argv; on failure returns false with the exit code in `*exit_code`: 0 for --help and
/// --version (printed by CLI11), kExitUsage for a bad command line, printed as
/// "tool: error: ..." in the words of common/options.h: an unknown option with the closest
/// real one ("unknown option --treads; did you mean --threads?"), a value that is not a number
/// of the option's type, a range that is violated.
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

/// "42s", "1m05s", "2h03m": a duration for progress lines, rounded to whole seconds (minutes
/// from an hour on); negative durations count as 0.
std::string format_duration(double seconds);

/// The text of one progress line: "<label> 42%", plus " (ETA 1m05s)" once the estimate means
/// something (at least a second of work seen, 0 < fraction < 1). The ETA assumes the rest goes
/// at the average rate so far: elapsed · (1 − f) / f.
std::string progress_text(const std::string& label, double fraction, double elapsed_seconds);

/// Where a ProgressPrinter writes, and its clock (tests substitute both).
struct ProgressSink {
    std::FILE* stream = stderr;
    bool tty = false;                 ///< rewrite one line with "\r", at most 10 times a second
    std::function<double()> seconds;  ///< a monotonic clock in seconds; empty: steady_clock
};

/// The one progress style of every tool: "<label> 42% (ETA 1m05s)" on stderr. On a terminal
/// the line is rewritten in place (at most 10 updates a second, and at least once a second so
/// the ETA moves) and ends with "<label> 100%" and the time taken; otherwise (a log file, CI) a
/// plain line at each quarter; nothing when quiet. Labels are "<tool>: <what>", e.g.
/// "hdr-render: rendering". Thread-safe.
class ProgressPrinter {
public:
    ProgressPrinter(std::string label, bool quiet);  ///< stderr, TTY-aware
    ProgressPrinter(std::string label, bool quiet, ProgressSink sink);
    ~ProgressPrinter();
    /// The callback to hand to libhdr.
    ProgressFn callback();
    void update(double fraction);
    void finish();

private:
    double now() const;

    std::string label_;
    bool quiet_;
    ProgressSink sink_;
    bool finished_ = false;
    int last_percent_ = -1;
    double start_ = 0.0;
    double last_print_ = -1.0;
    size_t last_length_ = 0;
    std::mutex mutex_;
};

/// Progress of a multi-stage library call (a `void(stage, fraction)` callback, e.g.
/// hdr::StageProgressFn): one ProgressPrinter line per stage, labelled with the stage name.
class StageProgress {
public:
    /// Lines are labelled "<tool>: <stage>".
    StageProgress(std::string tool, bool quiet) : tool_(std::move(tool)), quiet_(quiet) {}

    std::function<void(std::string_view, double)> callback();
    void finish();

private:
    std::string tool_;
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
