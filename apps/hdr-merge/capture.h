// SPDX-License-Identifier: MIT
#pragma once

// hdr-merge's flags for hand-held and moving scenes (issue #17): --align-model, --deghost,
// --reference, --ghost-mask, --no-align-check; which of them act together, and the lines that
// say what alignment and deghosting did.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hdr/core/error.h"
#include "hdr/merge/stack.h"

namespace hdr_merge {

struct CaptureOptions {
    bool align = false;           ///< --align (translation unless --align-model)
    std::string align_model;      ///< --align-model NAME (empty: not given)
    bool no_align_check = false;  ///< --no-align-check
    bool deghost = false;         ///< --deghost
    int reference = 0;            ///< --reference K, 1-based as in the frame table (0: best)
    std::string ghost_mask;       ///< --ghost-mask FILE
};

/// Adds the flags above to `app`.
void add_capture_options(CLI::App& app, CaptureOptions* o);

/// kInvalidArgument for flags that do not act: --reference and --ghost-mask without --deghost,
/// --no-align-check with --align or --align-model (alignment is then asked for, not detected),
/// and an unknown --align-model name (listing the valid ones).
hdr::Result<void> check_capture_flags(const CLI::App& app, const CaptureOptions& o);

/// Sets alignment and deghosting in `sp` from `o` (checked by check_capture_flags). A
/// --reference frame is the alignment's reference too.
void apply_capture(const CaptureOptions& o, hdr::merge::StackMergeParams* sp);

/// kInvalidArgument when --reference K is outside 1..frames.
hdr::Result<void> check_reference(const CaptureOptions& o, size_t frames);

/// What alignment and deghosting did, one line each, naming frames by file: the measured
/// misalignment (loudly when it made hdr-merge align), each frame's shift or warp, frames
/// dropped and why, the deghosting reference and the share of each frame rejected.
std::vector<std::string> capture_notes(const hdr::merge::StackMergeResult& r,
                                       const std::vector<std::string>& images);

}  // namespace hdr_merge
