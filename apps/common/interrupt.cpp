// SPDX-License-Identifier: MIT
#include "common/interrupt.h"

#include <csignal>

#include "hdr/io/atomic_file.h"

namespace hdr::cli {
namespace {

// Async-signal-safe throughout: remove_temporary_files only exchanges atomics and unlinks,
// and raise(3) is on POSIX's list. SA_RESETHAND has restored the default action by now, and
// the signal stays blocked until the handler returns, when it is delivered again and ends the
// process with the signal's own status.
extern "C" void remove_temporaries_and_reraise(int sig) {
    hdr::io::remove_temporary_files();
    std::raise(sig);
}

}  // namespace

void remove_temporaries_on_signals() {
    struct sigaction sa {};

    sa.sa_handler = remove_temporaries_and_reraise;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
        ::sigaction(sig, &sa, nullptr);
    }
}

}  // namespace hdr::cli
