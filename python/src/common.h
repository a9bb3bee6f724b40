// SPDX-License-Identifier: MIT
#pragma once

// What every binding file shares: errors to Python exceptions, images and frames between
// NumPy and libhdr, metadata dicts, progress callbacks, and running a library call with the
// GIL released.
//
// Ownership. An `hdr::Image` returned to Python is moved into a capsule that becomes the NumPy
// array's base object, so the array views the image's own pixels (no copy) and frees them when
// the last view goes. Such an array handed back (unsliced) is read in place; any other float32
// array is copied once into an `Image`, because every libhdr call that takes an image takes an
// owned `const Image&` (it carries metadata and is interleaved and unpadded), and there is no
// view overload. The copy runs with the GIL released.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/metadata.h"
#include "hdr/core/progress.h"
#include "hdr/response/response_curve.h"

namespace hdr::python {

namespace py = pybind11;

// --- Errors ---------------------------------------------------------------------------------

/// Registers libhdr's exception types on `m` (NotConvergedError); call once at import.
void register_exceptions(py::module_& m);

/// Raises the Python exception for `error` (see the module docstring for the mapping) and
/// throws py::error_already_set. `path`, when given, is the file the call was about: a kIoError
/// for a path that does not exist becomes FileNotFoundError with `filename` set.
[[noreturn]] void throw_error(const Error& error, const std::string& path = "");

/// The same for a call about several files: FileNotFoundError names the first that is missing.
[[noreturn]] void throw_error(const Error& error, const std::vector<std::string>& paths);

template <typename T>
T unwrap(Result<T>&& r, const std::string& path = "") {
    if (!r.ok()) {
        throw_error(r.error(), path);
    }
    return std::move(r).value();
}

inline void unwrap(Result<void>&& r, const std::string& path = "") {
    if (!r.ok()) {
        throw_error(r.error(), path);
    }
}

/// Raises TypeError / ValueError with `message` (bad dtype / bad shape or value).
[[noreturn]] void type_error(const std::string& message);
[[noreturn]] void value_error(const std::string& message);

// --- Images ---------------------------------------------------------------------------------

/// Live counts for the tests: images held by NumPy arrays, and input copies made.
long live_images();
long input_copies();

/// The image as an H×W×C float32 array that owns it (zero-copy; see the file comment). The
/// image's metadata is dropped (callers move it into a dict first).
py::array image_to_array(Image&& image);

/// A float32 image argument: an H×W or H×W×C array. Construct with the GIL held; `get()` may be
/// called without it (it copies a foreign array on first use, GIL-free).
class ImageArg {
public:
    /// `what` names the argument in errors ("image"). Raises TypeError for another dtype and
    /// ValueError for another rank or an empty array.
    ImageArg(const py::handle& obj, const char* what);

    /// Attaches metadata: a non-empty one forces a private copy (an image held by another array
    /// is never modified).
    void set_metadata(Metadata metadata);

    /// The image (an array that already holds a libhdr image, or a private copy). Call
    /// without the GIL for large images.
    const Image& get();

    /// True when get() will copy (or has copied) the pixels.
    bool copies() const { return borrowed_ == nullptr; }

    /// The private copy, moved out, for the library's consuming (`Image&&`) overloads; only when
    /// copies(). Call without the GIL.
    Image take();

    int width() const { return width_; }

    int height() const { return height_; }

    int channels() const { return channels_; }

private:
    void copy_in();

    py::object keep_;  // the array (keeps the buffer alive)
    const Image* borrowed_ = nullptr;
    const char* data_ = nullptr;
    int width_ = 0, height_ = 0, channels_ = 0;
    std::ptrdiff_t stride_y_ = 0, stride_x_ = 0, stride_c_ = 0;  // bytes
    std::optional<Image> owned_;
    Metadata metadata_;
};

/// uint8 / uint16 frames: a sequence of H×W or H×W×C arrays (dtype gives the bit depth). The
/// conversion to CodeImage runs in `convert()`, without the GIL.
class FramesArg {
public:
    FramesArg(const py::handle& seq, const char* what);

    /// The frames as CodeImages (converted on first call, in parallel).
    std::vector<CodeImage>& get();

    /// The frames as views for the calls that take CodeView (merge_exposures, merge_frames):
    /// C-contiguous arrays are read in place, 8-bit ones as bytes (no copy, no widening);
    /// others are converted by get() first.
    std::vector<CodeView> views();

    size_t size() const { return inputs_.size(); }

private:
    struct Input {
        const char* data = nullptr;
        int width = 0, height = 0, channels = 0, bits = 8;
        std::ptrdiff_t stride_y = 0, stride_x = 0, stride_c = 0;  // bytes
    };

    std::vector<py::object> keep_;
    std::vector<Input> inputs_;
    std::vector<CodeImage> frames_;
    bool converted_ = false;
};

/// A CodeImage as an H×W×C array: uint16 zero-copy for 16-bit, uint8 (a narrowing copy) for
/// 8-bit.
py::array codes_to_array(CodeImage&& codes);

// --- Response curves ------------------------------------------------------------------------

/// The (L, 3) float64 array of ln f^-1(z), columns R, G, B.
py::array_t<double> curve_to_array(const response::ResponseCurve& curve);

/// From an (L, 3), (L, 1) or (L,) array (one column: the same curve for R, G and B).
response::ResponseCurve curve_from_array(const py::handle& obj);

// --- Metadata -------------------------------------------------------------------------------

/// A dict: each key once; a key that repeats in the image (and "header_line" always) maps to a
/// list of strings, others to a string.
py::dict metadata_to_dict(const Metadata& m);

/// From a dict (None: empty). Values are str, or lists/tuples of str for repeated keys; numbers
/// are converted with repr(). Other types raise TypeError.
Metadata metadata_from_dict(const py::handle& obj);

// --- Sequences ------------------------------------------------------------------------------

std::vector<double> to_doubles(const py::handle& obj, const char* what);
std::vector<std::string> to_paths(const py::handle& obj, const char* what);
std::string to_path(const py::handle& obj, const char* what);

/// A 1-D float64 array copied from a vector.
py::array_t<double> to_array(const std::vector<double>& v);

// --- Progress, interruption and the GIL -----------------------------------------------------

/// Bridges a Python `progress(fraction)` callable to a ProgressFn. The ProgressFn re-acquires
/// the GIL to call it (it may be called from any library worker thread), at most once per
/// 1/1000 of progress and always at 1. If the callable raises, it is not called again, the
/// exception is kept and re-raised by `rethrow()` after the library call, and the cancel flag
/// (when given) is set.
class Progress {
public:
    explicit Progress(const py::handle& callable, std::atomic<bool>* cancel = nullptr);
    ~Progress();

    /// The ProgressFn to hand to the library (empty when no callable was given).
    ProgressFn fn();

    /// A StageProgressFn for merge_frames / merge_stack: stages map to consecutive parts of
    /// [0, 1] given their relative weights, so `progress` sees one increasing fraction.
    StageProgressFn stage_fn(std::vector<std::pair<std::string, double>> stage_weights);

    /// Re-raises the callable's exception, if any (GIL held).
    void rethrow();

private:
    void report(double fraction);

    struct State;
    std::shared_ptr<State> state_;
};

/// Runs `fn` (a library call) with the GIL released and returns its result. Python signals are
/// looked at when it returns: a pending KeyboardInterrupt is raised then (and the result
/// dropped). Calls that cannot be cancelled use this.
template <typename F>
auto run_released(F&& fn) -> decltype(fn()) {
    std::optional<decltype(fn())> out;
    {
        py::gil_scoped_release release;
        out.emplace(fn());
    }
    if (PyErr_CheckSignals() != 0) {
        throw py::error_already_set();
    }
    return std::move(*out);
}

/// Like run_released for a call that polls `cancel` (render). On the main thread the call runs
/// on a helper thread while this one waits and checks for Python signals every 50 ms; on a
/// signal (Ctrl-C) `cancel` is set, the call returns early, and the exception is raised. On
/// other threads (which never see signals) the call runs directly.
template <typename F>
auto run_cancellable(F&& fn, std::atomic<bool>* cancel) -> decltype(fn());

namespace detail {
/// The implementation of run_cancellable: runs `body` on a helper thread, polling signals.
void run_polling(const std::function<void()>& body, std::atomic<bool>* cancel);
}  // namespace detail

template <typename F>
auto run_cancellable(F&& fn, std::atomic<bool>* cancel) -> decltype(fn()) {
    std::optional<decltype(fn())> out;
    detail::run_polling([&] { out.emplace(fn()); }, cancel);
    return std::move(*out);
}

// --- Parameters -----------------------------------------------------------------------------

/// Parses an enum name with the library's parser and raises ValueError (listing the valid
/// names, as the parser's message does) on failure.
template <typename E>
E parse_name(Result<E> (*parse)(const std::string&), const py::handle& name, const char* what) {
    if (!py::isinstance<py::str>(name)) {
        type_error(std::string(what) + ": expected a str, got " +
                   py::str(py::type::handle_of(name).attr("__name__")).cast<std::string>());
    }
    Result<E> r = parse(name.cast<std::string>());
    if (!r.ok()) {
        throw_error(r.error().with_context(what));
    }
    return *r;
}

// --- Registration ---------------------------------------------------------------------------

void register_io(py::module_& m);
void register_merge(py::module_& m);
void register_tonemap(py::module_& m);
void register_mie(py::module_& mie);
void register_media(py::module_& media);
void register_render(py::module_& m);
void register_testing(py::module_& testing);

}  // namespace hdr::python
