// SPDX-License-Identifier: MIT
#pragma once

/// Write-then-rename, so that an output file appears only when complete.
///
/// Use this for: every file libhdr writes. `write_atomically(path, fn)` calls
/// `fn(temp_path)` with a unique temporary path in the target's directory; if `fn` succeeds the
/// temporary is renamed onto `path` (atomic on POSIX within one filesystem), otherwise it is
/// removed and the error returned. The target is untouched on failure.
///
/// Interrupted processes: every temporary path is registered for its lifetime, so that a
/// program's SIGINT/SIGTERM handler can call `remove_temporary_files()` and leave no
/// `.NAME.tmp-PID-N` behind. libhdr installs no signal handler itself (that is the program's
/// choice; the libhdr tools install one in apps/common).

#include <functional>
#include <string>

#include "hdr/core/error.h"

namespace hdr::io {

Result<void> write_atomically(const std::string& path,
                              const std::function<Result<void>(const std::string& temp_path)>& fn);

/// Unlinks the temporary file of every write_atomically call in progress in this process.
/// Async-signal-safe (it reads C strings built before registration with atomic exchanges and
/// calls only unlink(2)), so it may be called from a signal handler; the process should then
/// end (re-raise the signal), since the interrupted writes go on into unlinked files. Up to
/// 256 concurrent writes are registered; beyond that a temporary is not (it is still removed
/// on any failure that is not a signal). Each temporary is removed at most once.
void remove_temporary_files() noexcept;

/// Convenience: writes `bytes` to `path` atomically.
Result<void> write_file_atomically(const std::string& path, const std::string& bytes);

/// Reads a whole file into memory; errors name the file.
Result<std::string> read_file(const std::string& path);

}  // namespace hdr::io
