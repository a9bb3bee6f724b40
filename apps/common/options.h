// SPDX-License-Identifier: MIT
#pragma once

// The conventions every tool shares on its command line (issue #20, "one set of
// conventions"): the same --threads and -q/--quiet flags, range checks with readable messages,
// refusal of flags that do not apply, typo suggestions, distinct inputs and output extensions
// checked as usage errors (exit 1). CLI helpers only (static library hdr_cli).

#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "hdr/core/error.h"
#include "hdr/io/image_io.h"

namespace hdr::cli {

/// Adds `--threads N` (>= 0; 0 = all cores; more than the hardware is capped with a note, see
/// ThreadLimit in common/resources.h), with the same help text on every tool.
CLI::Option* add_threads_option(CLI::App& app, int* threads);

/// Adds `-q,--quiet` with the same help text on every tool.
CLI::Option* add_quiet_flag(CLI::App& app, bool* quiet);

/// CLI11 validators with readable messages, e.g. "--samples: must be > 0, got 0", and help
/// texts "POSITIVE", "NONNEGATIVE" (bounds of 0, as CLI11's own), "> 2", "in [0, 1]"; bounds print
/// as hdr::format_number does ("0", "1e+06", "3.5"), never "0.000000" or 309 digits. Values that
/// are not numbers get "'abc' is not a number". Bounds may be infinite
/// (std::numeric_limits<double>::infinity()).
CLI::Validator in_range(double lo, double hi);  ///< lo <= v <= hi
CLI::Validator at_least(double lo);             ///< v >= lo
CLI::Validator greater_than(double lo);         ///< v > lo

/// The names among `names` (as "--flag") that were given on the command line, in that order.
std::vector<std::string> given(const CLI::App& app, const std::vector<std::string_view>& names);

/// kInvalidArgument "--a does not apply <context>" (or "--a and --b do not apply ...") when any
/// of `names` was given; ok otherwise. For flags that must act or be refused.
Result<void> refuse_given(const CLI::App& app,
                          const std::vector<std::string_view>& names,
                          const std::string& context);

/// Levenshtein distance between two strings (insertions, deletions, substitutions).
int edit_distance(std::string_view a, std::string_view b);

/// The long or short option of `app` closest to `arg` ("--treads" or "--treads=4" ->
/// "--threads"), if one is close enough to be a typo (distance <= 2, and less than half the
/// name); nullopt otherwise.
std::optional<std::string> closest_option(const CLI::App& app, std::string_view arg);

/// kInvalidArgument naming the repeated file when two of `paths` are the same file: the same
/// path, the same path spelled differently ("a.jpg", "./a.jpg"), or links to one file. `what`
/// names the list in the message ("--combine", "frames").
Result<void> check_distinct_files(const std::vector<std::string>& paths, const std::string& what);

/// The format of output `path` from its extension, if it is one of `allowed`; otherwise
/// kInvalidArgument (a usage error, exit 1 on every tool) naming the path and listing the
/// allowed extensions.
Result<io::FileFormat> check_output_extension(const std::string& path,
                                              std::initializer_list<io::FileFormat> allowed);

}  // namespace hdr::cli
