// SPDX-License-Identifier: MIT
#pragma once

// Private to libhdr/src/io: room for a big buffer (a decoded frame, an EXR's half pixels) on
// transparent huge pages.

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hdr::io::detail {

/// `n` values of room in `v` (v.reserve(n)), on transparent huge pages where the kernel gives
/// them only on request (Linux's THP "madvise" mode, Debian's default): a 73 MB frame is then
/// 37 page faults when it is first written instead of 18,000 (measured effect on the whole
/// merge: docs/measurements.md "#17 (session 5) whole merge"). Only the reservation: the
/// caller writes the values. Advice only: where the kernel refuses it, the pages are ordinary.
template <class T>
void reserve_on_huge_pages(std::vector<T>& v, size_t n) {
    v.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr uintptr_t kHuge = uintptr_t{2} << 20;
    const auto begin = reinterpret_cast<uintptr_t>(v.data());
    const uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t last = (begin + n * sizeof(T)) & ~(kHuge - 1);
    if (last > first) {
        madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    }
#endif
}

}  // namespace hdr::io::detail
