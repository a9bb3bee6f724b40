// SPDX-License-Identifier: MIT
#include "hdr/io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace hdr::io {
namespace {

// The registry of live temporary paths. A slot holds a heap copy of the path made before the
// file exists; registration and removal are lock-free exchanges, so that the signal handler
// (remove_temporary_files) and a writing thread agree on who owns each string: whoever takes
// it out of the slot. The handler only unlinks (it may not free: free is not
// async-signal-safe); it parks the string it took in g_taken, where the writer's
// unregistration frees it if the process goes on (a test calls the handler's routine
// directly), so nothing is lost to LeakSanitizer. Process-wide state by nature: signals are.
constexpr size_t kSlots = 256;
std::atomic<char*> g_slots[kSlots];
std::atomic<char*> g_taken[kSlots];
static_assert(std::atomic<char*>::is_always_lock_free, "the signal handler needs lock-free slots");

/// Registers `path`; returns the slot index or kSlots when every slot is taken.
size_t register_temp(const std::string& path) {
    char* copy = new char[path.size() + 1];
    std::memcpy(copy, path.c_str(), path.size() + 1);
    for (size_t i = 0; i < kSlots; ++i) {
        char* expected = nullptr;
        if (g_slots[i].compare_exchange_strong(expected, copy)) {
            return i;
        }
    }
    delete[] copy;
    return kSlots;
}

void unregister_temp(size_t slot) {
    if (slot < kSlots) {
        if (char* mine = g_slots[slot].exchange(nullptr)) {
            delete[] mine;
        } else {
            // The handler took it; once it has parked it (after its unlink), free it here.
            delete[] g_taken[slot].exchange(nullptr);
        }
    }
}

/// Unregisters the temporary on every way out of write_atomically.
struct TempRegistration {
    size_t slot;

    explicit TempRegistration(const std::string& tmp) : slot(register_temp(tmp)) {}

    ~TempRegistration() { unregister_temp(slot); }

    TempRegistration(const TempRegistration&) = delete;
    TempRegistration& operator=(const TempRegistration&) = delete;
};

std::string temp_path_for(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    std::filesystem::path p(path);
    std::ostringstream name;
    // Hidden, unique per process and call, and in the target's directory so rename() is atomic.
    name << "." << p.filename().string() << ".tmp-" << ::getpid() << "-" << counter++;
    return (p.parent_path() / name.str()).string();
}

}  // namespace

Result<void> write_atomically(const std::string& path,
                              const std::function<Result<void>(const std::string&)>& fn) {
    if (path.empty()) {
        return make_error(ErrorCode::kInvalidArgument, "", "empty output path");
    }
    std::error_code ec;
    std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
        return make_error(ErrorCode::kIoError, path, "directory does not exist");
    }
    const std::string tmp = temp_path_for(path);
    const TempRegistration registration(tmp);  // before the file exists
    Result<void> r = fn(tmp);
    if (!r.ok()) {
        std::filesystem::remove(tmp, ec);
        return r;
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        int err = errno;
        std::filesystem::remove(tmp, ec);
        return make_error(ErrorCode::kIoError,
                          path,
                          std::string("cannot rename into place: ") + std::strerror(err));
    }
    return {};
}

void remove_temporary_files() noexcept {
    for (size_t i = 0; i < kSlots; ++i) {
        if (char* p = g_slots[i].exchange(nullptr)) {
            ::unlink(p);
            g_taken[i].store(p);  // after the unlink: the writer may free it from now on
        }
    }
}

Result<void> write_file_atomically(const std::string& path, const std::string& bytes) {
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) {
            return make_error(ErrorCode::kIoError, path, "cannot create file");
        }
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) {
            return make_error(ErrorCode::kIoError, path, "write failed (disk full?)");
        }
        return {};
    });
}

Result<std::string> read_file(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        return make_error(ErrorCode::kIoError, path, "is a directory");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot open: ") + std::strerror(errno));
    }
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0) {
        return make_error(ErrorCode::kIoError, path, "cannot determine file size");
    }
    in.seekg(0, std::ios::beg);
    std::string bytes(static_cast<size_t>(size), '\0');
    in.read(bytes.data(), size);
    if (in.gcount() != size) {
        return make_error(ErrorCode::kIoError, path, "read failed");
    }
    return bytes;
}

}  // namespace hdr::io
