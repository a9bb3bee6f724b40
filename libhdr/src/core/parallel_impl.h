// SPDX-License-Identifier: MIT
#pragma once

// Internal to libhdr: the one place where a `threads` parameter (0 = all cores, n > 0 = at
// most n threads) becomes a oneTBB arena. Private because oneTBB is a private dependency; the
// parallel algorithms of every module run their loops inside run_in_arena(threads, ...).

#include <utility>

#include <tbb/task_arena.h>

namespace hdr::detail {

/// The number of threads a `threads` parameter asks for: itself when > 0; otherwise ("all
/// cores") the concurrency of the calling arena, which is oneTBB's default (every core the
/// process may run on) unless the caller itself runs inside a smaller arena. For reports.
inline int resolve_threads(int requested) {
    return requested > 0 ? requested : tbb::this_task_arena::max_concurrency();
}

/// Calls f() so that the oneTBB loops it starts use at most `threads` threads, the calling
/// thread included: inside a new arena of that many slots when threads > 0, in the calling
/// arena (all cores, as resolve_threads) when threads <= 0. Returns when f and its tasks are
/// done; f runs on the calling thread and its exceptions propagate. A template, so the hot
/// loops inside f are not called through a std::function.
template <class F>
void run_in_arena(int threads, F&& f) {
    if (threads <= 0) {
        std::forward<F>(f)();
        return;
    }
    tbb::task_arena arena(threads);
    arena.execute(f);
}

}  // namespace hdr::detail
