// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include <tbb/parallel_for.h>

#include "hdr/core/error.h"

#include "core/huge_pages_impl.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace hdr::detail {
namespace {

// madvise(MADV_HUGEPAGE) on [first, last), both 2 MB-aligned.
void advise_aligned(uintptr_t first, uintptr_t last) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (last > first) {
        ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    }
#else
    (void)first;
    (void)last;
#endif
}

}  // namespace

void advise_huge_pages(void* data, size_t bytes) {
    constexpr uintptr_t kHuge = kHugePageBytes;
    if (bytes < 2 * kHuge) {
        return;
    }
    const auto begin = reinterpret_cast<uintptr_t>(data);
    advise_aligned((begin + kHuge - 1) & ~(kHuge - 1), (begin + bytes) & ~(kHuge - 1));
}

void populate_pages_in_parallel(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    constexpr size_t kMinBytes = size_t{4} << 20;
    if (bytes < kMinBytes) {
        return;
    }
    // 2 MB-aligned pieces (madvise wants page-aligned starts); the ends go with the first and
    // last piece, rounded to whole 4 KB pages inside the buffer's own pages.
    constexpr uintptr_t kPage = 4096;
    const auto begin = reinterpret_cast<uintptr_t>(data) & ~(kPage - 1);
    const auto end = reinterpret_cast<uintptr_t>(data) + bytes;
    const size_t pieces = (end - begin + kHugePageBytes - 1) / kHugePageBytes;
    tbb::parallel_for(size_t{0}, pieces, [&](size_t i) {
        const uintptr_t a = begin + i * kHugePageBytes;
        const uintptr_t b = std::min(end, a + kHugePageBytes);
        // A failure (an old kernel: EINVAL) leaves the pages to fault on first touch.
        ::madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
    });
#else
    (void)data;
    (void)bytes;
#endif
}

void FreeDeleter::operator()(void* p) const {
    std::free(p);
}

HugePageBuffer allocate_huge_pages(size_t bytes) {
    const size_t rounded =
        std::max((bytes + kHugePageBytes - 1) / kHugePageBytes, size_t{1}) * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
    HDR_CHECK(p != nullptr) << "out of memory for " << bytes << " bytes";
    const auto begin = reinterpret_cast<uintptr_t>(p);
    advise_aligned(begin, begin + rounded);
    return HugePageBuffer(p);
}

}  // namespace hdr::detail
