// SPDX-License-Identifier: MIT
#pragma once

// hdr-merge's raw stacks (issue #17): the flags that only raw frames take (--wb, --demosaic),
// the flags raw frames refuse (response recovery, code-value weighting, alignment and
// deghosting), and the merge itself (pipeline::merge_raw_stack).

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hdr/core/error.h"
#include "hdr/pipeline/raw_stack.h"

namespace hdr_merge {

struct RawOptions {
    std::string wb = "as-shot";    ///< --wb
    std::string demosaic = "ahd";  ///< --demosaic
};

/// Adds --wb and --demosaic to `app`.
void add_raw_options(CLI::App& app, RawOptions* o);

/// For a raw stack: kInvalidArgument for every given flag that does not act on raw frames
/// (saying why), and for a bad --wb or --demosaic. For other stacks: --wb and --demosaic are
/// refused.
hdr::Result<void> check_raw_flags(const CLI::App& app, const RawOptions& o, bool raw);

/// The library parameters the flags mean (checked by check_raw_flags).
hdr::pipeline::RawStackParams raw_params(const RawOptions& o, int threads);

/// One line on what the merge did: frames, white balance, clipped sites per frame.
std::vector<std::string> raw_notes(const hdr::pipeline::RawStackResult& r,
                                   const std::vector<std::string>& images);

}  // namespace hdr_merge
