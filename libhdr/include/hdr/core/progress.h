// SPDX-License-Identifier: MIT
#pragma once

/// Progress reporting without printing: long-running library calls take an optional
/// `ProgressFn` and call it with the fraction done in [0, 1]. CLIs turn it into a TTY-aware
/// line on stderr (apps/common). The callback may be called from worker threads, but never
/// concurrently with itself (callers serialise), and it must be cheap.

#include <functional>
#include <string_view>

namespace hdr {

using ProgressFn = std::function<void(double fraction_done)>;

/// Progress of a multi-stage call (merge_frames, pipeline::merge_stack): the stage
/// ("calibrating", "refining", "merging") and the fraction of it done, in [0, 1]. Same rules
/// as ProgressFn. Every long call takes its callback as its last argument, defaulted to none.
using StageProgressFn = std::function<void(std::string_view stage, double fraction)>;

}  // namespace hdr
