// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cstdint>
#include <cstdlib>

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
