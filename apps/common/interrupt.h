// SPDX-License-Identifier: MIT
#pragma once

// Ctrl-C and kill leave no temporary files behind (issue #20). Separate from cli.h so that the
// tools' other shared helpers stay in their own file.

namespace hdr::cli {

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporary file of every
/// write in progress (io::remove_temporary_files: the `.NAME.tmp-PID-N` beside each target)
/// and then end the process by the same signal, restored to its default action, so that a
/// shell or a scheduler sees what happened: exit status 128 + N, i.e. 130 for Ctrl-C (SIGINT)
/// and 143 for SIGTERM, as for any program killed by a signal. Finished outputs are kept;
/// an interrupted output never appears (files are renamed into place only when complete).
/// init_app calls it, so every tool has it; a tool may install its own SIGINT handler after
/// it (hdr-render does, to stop rendering and say so), which then takes precedence.
void remove_temporaries_on_signals();

}  // namespace hdr::cli
