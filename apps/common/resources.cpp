// SPDX-License-Identifier: MIT
#include "common/resources.h"

#include <cstdio>
#include <iostream>

#include <sched.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include "hdr/core/format.h"

namespace hdr::cli {

int hardware_threads() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (::sched_getaffinity(0, sizeof set, &set) == 0) {
        const int n = CPU_COUNT(&set);
        if (n > 0) {
            return n;
        }
    }
    const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? static_cast<int>(n) : 1;
}

int capped_threads(int requested, bool* capped) {
    const int hw = hardware_threads();
    const bool cap = requested > hw;
    if (capped != nullptr) {
        *capped = cap;
    }
    return cap ? hw : requested;
}

ThreadLimit::ThreadLimit(const std::string& tool, int requested, bool quiet) {
    bool capped = false;
    threads_ = capped_threads(requested, &capped);
    if (capped && !quiet) {
        std::cerr << tool << ": note: --threads " << requested << " capped at the " << threads_
                  << " hardware thread" << (threads_ == 1 ? "" : "s") << "\n";
    }
    if (threads_ > 0) {
        control_ = std::make_shared<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads_));
    }
}

ThreadLimit::~ThreadLimit() = default;

uint64_t physical_memory_bytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long page = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) : 0;
}

Result<void> check_memory(const std::string& what, uint64_t bytes, uint64_t available) {
    if (available == 0) {
        available = physical_memory_bytes();
    }
    if (available == 0 || bytes <= available) {
        return {};
    }
    return make_error(ErrorCode::kInvalidArgument,
                      "",
                      what + " needs about " + format_bytes(bytes) +
                          " of memory, more than this machine's " + format_bytes(available));
}

}  // namespace hdr::cli
