// SPDX-License-Identifier: MIT
#pragma once

// Bounded resources for the tools (issue #20): threads capped at the hardware, and memory
// estimates checked against the machine before any large allocation. CLI helpers only.

#include <cstdint>
#include <memory>
#include <string>

#include "hdr/core/error.h"

namespace hdr::cli {

/// The hardware threads this process may run on (its CPU affinity mask; at least 1).
int hardware_threads();

/// The threads a `--threads` request gives: `requested` when 0 (all cores) or at most the
/// hardware, else hardware_threads(). `*capped` (optional) says whether it was capped.
int capped_threads(int requested, bool* capped = nullptr);

/// The process-wide thread limit of a tool, from its --threads value. Caps the value at the
/// hardware (more threads than cores only oversubscribe, and oneTBB refuses them with a raw
/// warning), prints one note when it did ("tool: note: --threads 100000 capped at the 2
/// hardware threads") unless quiet, and while alive limits every oneTBB loop of the process
/// to threads() (0: no limit). Construct it once in main, after parsing, before any work.
class ThreadLimit {
public:
    ThreadLimit(const std::string& tool, int requested, bool quiet);
    ~ThreadLimit();
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;

    /// The value to pass on as the library's `threads` (0 = all cores).
    int threads() const { return threads_; }

private:
    int threads_ = 0;
    std::shared_ptr<void> control_;  // a tbb::global_control (oneTBB stays out of this header)
};

/// Physical memory of the machine, bytes (0 when it cannot be told).
uint64_t physical_memory_bytes();

/// Refuses work that needs more memory than the machine has: kInvalidArgument "<what> needs
/// about 9.6 GB of memory, more than this machine's 8.2 GB" when `bytes` exceeds
/// `available` (default: physical_memory_bytes(); 0 means unknown, then nothing is refused).
Result<void> check_memory(const std::string& what, uint64_t bytes, uint64_t available = 0);

}  // namespace hdr::cli
