// SPDX-License-Identifier: MIT
#pragma once

// Transparent huge pages for large, freshly allocated buffers (Linux), used by core's Image, the
// LDR codec's frame buffers and the tone mapper's scratch. Why: first-touch page faults
// dominate the cost of large fresh buffers on virtual machines, about 3 ms per MB with 4 KB
// pages on the 2-core VM we measured (0.4 s of CPU for one 10-megapixel RGB float image,
// 0.1 s for one level of the tone mapper's acuity pyramid); 2 MB pages make 512 times fewer
// faults. Without Linux THP these are no-ops (ordinary pages, ordinary allocations).

#include <cstddef>
#include <memory>

namespace hdr::detail {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;

/// Asks for transparent huge pages for [data, data + bytes) before its first touch. Only the
/// 2 MB-aligned interior can be advised, so buffers under two huge pages are left alone; a
/// failure just leaves ordinary pages.
void advise_huge_pages(void* data, size_t bytes);

/// Faults in the pages of [data, data + bytes) on oneTBB's threads (madvise
/// MADV_POPULATE_WRITE, 2 MB at a time) so that the kernel's zeroing of fresh pages, which
/// otherwise falls on the one thread that first writes the buffer, is shared by the cores.
/// Contents are unchanged (pages already present stay as they are); buffers under 4 MB, and
/// systems without it, are left to fault on first touch.
void populate_pages_in_parallel(void* data, size_t bytes);

struct FreeDeleter {
    void operator()(void* p) const;
};

/// Memory owned by a HugePageBuffer: 2 MB-aligned, whole huge pages, advised before use.
using HugePageBuffer = std::unique_ptr<void, FreeDeleter>;

/// At least `bytes` (rounded up to whole 2 MB pages, at least one) of fresh memory, 2 MB-aligned
/// and advised for huge pages. Aborts (HDR_CHECK) when the allocation fails.
HugePageBuffer allocate_huge_pages(size_t bytes);

}  // namespace hdr::detail
