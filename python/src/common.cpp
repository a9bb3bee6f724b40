// SPDX-License-Identifier: MIT
#include "common.h"

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <filesystem>
#include <thread>

#include <pythread.h>
#include <tbb/parallel_for.h>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hdr::python {
namespace {

constexpr const char* kImageCapsule = "libhdr.Image";
constexpr const char* kCodesCapsule = "libhdr.CodeImage";

std::atomic<long> g_live_images{0};
std::atomic<long> g_input_copies{0};
PyObject* g_not_converged = nullptr;
unsigned long g_main_thread = 0;

struct OwnedImage {
    Image image;
};

struct OwnedCodes {
    CodeImage codes;
};

std::string type_name(const py::handle& obj) {
    return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

std::string shape_string(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) {
        s += (i ? ", " : "") + std::to_string(a.shape(i));
    }
    return s + (a.ndim() == 1 ? ",)" : ")");
}

/// Raises `type(message)` with the attribute `code` set to the library's error-code name.
[[noreturn]] void raise(PyObject* type, const std::string& message, const char* code) {
    py::object exc = py::reinterpret_borrow<py::object>(type)(message);
    exc.attr("code") = code;
    PyErr_SetObject(type, exc.ptr());
    throw py::error_already_set();
}

const char* code_name(ErrorCode code) {
    switch (code) {
        case ErrorCode::kInvalidArgument:
            return "invalid_argument";
        case ErrorCode::kInvalidData:
            return "invalid_data";
        case ErrorCode::kIoError:
            return "io_error";
        case ErrorCode::kCorruptData:
            return "corrupt_data";
        case ErrorCode::kUnsupported:
            return "unsupported";
        case ErrorCode::kNotConverged:
            return "not_converged";
        case ErrorCode::kInternal:
            return "internal";
    }
    return "internal";
}

/// Transparent huge pages for a large buffer before its first touch (as libhdr's Image does):
/// first-touch page faults dominate filling a fresh frame-sized buffer on a VM.
void advise_huge_pages(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr size_t kHuge = size_t{2} << 20;
    const auto begin = reinterpret_cast<uintptr_t>(data);
    const uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t last = (begin + bytes) & ~(kHuge - 1);
    if (last > first) {
        madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    }
#else
    (void)data;
    (void)bytes;
#endif
}

/// Rows per parallel task for a copy of `row_bytes` per row (about 256 KB per task).
size_t rows_per_task(size_t row_bytes) {
    return std::max<size_t>(1, (size_t{256} << 10) / std::max<size_t>(1, row_bytes));
}

}  // namespace

// --- Errors ---------------------------------------------------------------------------------

void register_exceptions(py::module_& m) {
    g_not_converged = PyErr_NewExceptionWithDoc(
        "libhdr.NotConvergedError",
        "An iterative method failed in a way that leaves no usable result (ErrorCode "
        "kNotConverged). A subclass of RuntimeError. A solve that merely stopped early is not "
        "an error: see the report's 'converged'.",
        PyExc_RuntimeError,
        nullptr);
    if (g_not_converged == nullptr) {
        throw py::error_already_set();
    }
    m.attr("NotConvergedError") = py::reinterpret_borrow<py::object>(g_not_converged);
    g_main_thread =
        py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
}

void throw_error(const Error& error, const std::string& path) {
    const char* code = code_name(error.code);
    switch (error.code) {
        case ErrorCode::kIoError: {
            std::error_code ec;
            if (!path.empty() && !std::filesystem::exists(path, ec)) {
                py::object exc =
                    py::reinterpret_borrow<py::object>(PyExc_FileNotFoundError)(error.message);
                exc.attr("errno") = ENOENT;
                exc.attr("strerror") = std::strerror(ENOENT);
                exc.attr("filename") = path;
                exc.attr("code") = code;
                PyErr_SetObject(PyExc_FileNotFoundError, exc.ptr());
                throw py::error_already_set();
            }
            raise(PyExc_OSError, error.message, code);
        }
        case ErrorCode::kCorruptData:
        case ErrorCode::kInvalidData:
        case ErrorCode::kInvalidArgument:
        case ErrorCode::kUnsupported:
            raise(PyExc_ValueError, error.message, code);
        case ErrorCode::kNotConverged:
            raise(g_not_converged, error.message, code);
        case ErrorCode::kInternal:
            break;
    }
    raise(PyExc_RuntimeError, error.message, code);
}

void throw_error(const Error& error, const std::vector<std::string>& paths) {
    if (error.code == ErrorCode::kIoError) {
        for (const std::string& p : paths) {
            std::error_code ec;
            if (!std::filesystem::exists(p, ec)) {
                throw_error(error, p);
            }
        }
    }
    throw_error(error);
}

void type_error(const std::string& message) {
    throw py::type_error(message);
}

void value_error(const std::string& message) {
    throw py::value_error(message);
}

// --- Images ---------------------------------------------------------------------------------

long live_images() {
    return g_live_images.load();
}

long input_copies() {
    return g_input_copies.load();
}

py::array image_to_array(Image&& image) {
    auto owned = std::make_unique<OwnedImage>(OwnedImage{std::move(image)});
    owned->image.metadata() = Metadata{};
    const Image& im = owned->image;
    const std::vector<py::ssize_t> shape{im.height(), im.width(), im.channels()};
    const auto item = static_cast<py::ssize_t>(sizeof(float));
    const std::vector<py::ssize_t> strides{
        item * im.width() * im.channels(), item * im.channels(), item};
    if (im.empty()) {
        return py::array(py::dtype::of<float>(), shape, strides);
    }
    float* data = owned->image.data().data();
    PyObject* capsule = PyCapsule_New(owned.get(), kImageCapsule, [](PyObject* cap) {
        delete static_cast<OwnedImage*>(PyCapsule_GetPointer(cap, kImageCapsule));
        --g_live_images;
    });
    if (capsule == nullptr) {
        throw py::error_already_set();
    }
    owned.release();
    ++g_live_images;
    return py::array(
        py::dtype::of<float>(), shape, strides, data, py::reinterpret_steal<py::object>(capsule));
}

ImageArg::ImageArg(const py::handle& obj, const char* what) {
    const std::string expected =
        std::string(what) + ": expected a float32 numpy array of shape (H, W) or (H, W, C)";
    if (!py::isinstance<py::array>(obj)) {
        type_error(expected + ", got " + type_name(obj));
    }
    py::array a = py::reinterpret_borrow<py::array>(obj);
    if (!py::isinstance<py::array_t<float>>(a)) {
        type_error(expected + ", got dtype " + py::str(a.dtype()).cast<std::string>() +
                   " (convert with .astype(numpy.float32))");
    }
    if (a.ndim() != 2 && a.ndim() != 3) {
        value_error(expected + ", got shape " + shape_string(a));
    }
    const py::ssize_t h = a.shape(0), w = a.shape(1), c = a.ndim() == 3 ? a.shape(2) : 1;
    if (h > INT32_MAX || w > INT32_MAX || c > INT32_MAX || c < 1) {
        value_error(expected + ", got shape " + shape_string(a));
    }
    keep_ = a;
    height_ = static_cast<int>(h);
    width_ = static_cast<int>(w);
    channels_ = static_cast<int>(c);
    data_ = static_cast<const char*>(a.data());
    stride_y_ = a.strides(0);
    stride_x_ = a.strides(1);
    stride_c_ = a.ndim() == 3 ? a.strides(2) : static_cast<std::ptrdiff_t>(sizeof(float));

    // An unsliced array over a libhdr image (read, merge, tone map, render results) is used in
    // place: same first pixel, same shape, C order.
    py::object base = a.base();
    if (base && PyCapsule_CheckExact(base.ptr()) && PyCapsule_IsValid(base.ptr(), kImageCapsule)) {
        const auto* owned =
            static_cast<const OwnedImage*>(PyCapsule_GetPointer(base.ptr(), kImageCapsule));
        const Image& im = owned->image;
        if (static_cast<const void*>(im.data().data()) == a.data() && im.height() == height_ &&
            im.width() == width_ && im.channels() == channels_ &&
            (a.flags() & py::array::c_style) != 0) {
            borrowed_ = &im;
        }
    }
}

void ImageArg::set_metadata(Metadata metadata) {
    if (!metadata.empty()) {
        borrowed_ = nullptr;
    }
    metadata_ = std::move(metadata);
}

void ImageArg::copy_in() {
    owned_.emplace(width_, height_, channels_);
    ++g_input_copies;
    Image& im = *owned_;
    const size_t row_floats = static_cast<size_t>(width_) * channels_;
    const bool contiguous_rows =
        stride_c_ == static_cast<std::ptrdiff_t>(sizeof(float)) &&
        stride_x_ == static_cast<std::ptrdiff_t>(sizeof(float)) * channels_;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, height_, rows_per_task(row_floats * sizeof(float))),
        [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                const char* src = data_ + y * stride_y_;
                float* dst = im.row(y);
                if (contiguous_rows) {
                    std::memcpy(dst, src, row_floats * sizeof(float));
                    continue;
                }
                for (int x = 0; x < width_; ++x) {
                    const char* px = src + x * stride_x_;
                    for (int c = 0; c < channels_; ++c) {
                        std::memcpy(dst++, px + c * stride_c_, sizeof(float));
                    }
                }
            }
        });
    im.metadata() = metadata_;
}

const Image& ImageArg::get() {
    if (borrowed_ != nullptr) {
        return *borrowed_;
    }
    if (!owned_) {
        copy_in();
    }
    return *owned_;
}

Image ImageArg::take() {
    HDR_CHECK(borrowed_ == nullptr) << "take() on a borrowed image";
    if (!owned_) {
        copy_in();
    }
    Image out = std::move(*owned_);
    owned_.reset();
    return out;
}

FramesArg::FramesArg(const py::handle& seq, const char* what) {
    if (py::isinstance<py::array>(seq) || py::isinstance<py::str>(seq) ||
        !py::isinstance<py::sequence>(seq)) {
        type_error(std::string(what) +
                   ": expected a list of uint8 or uint16 arrays of shape (H, W) or (H, W, 3), "
                   "got " +
                   type_name(seq));
    }
    for (const py::handle item : py::reinterpret_borrow<py::sequence>(seq)) {
        const std::string name = std::string(what) + "[" + std::to_string(inputs_.size()) + "]";
        const std::string expected =
            name + ": expected a uint8 or uint16 numpy array of shape (H, W) or (H, W, 3)";
        if (!py::isinstance<py::array>(item)) {
            type_error(expected + ", got " + type_name(item));
        }
        py::array a = py::reinterpret_borrow<py::array>(item);
        Input in;
        if (py::isinstance<py::array_t<uint8_t>>(a)) {
            in.bits = 8;
        } else if (py::isinstance<py::array_t<uint16_t>>(a)) {
            in.bits = 16;
        } else {
            type_error(expected + ", got dtype " + py::str(a.dtype()).cast<std::string>());
        }
        if ((a.ndim() != 2 && a.ndim() != 3) ||
            (a.ndim() == 3 && a.shape(2) != 3 && a.shape(2) != 1)) {
            value_error(expected + ", got shape " + shape_string(a));
        }
        if (a.shape(0) > INT32_MAX || a.shape(1) > INT32_MAX) {
            value_error(expected + ", got shape " + shape_string(a));
        }
        in.data = static_cast<const char*>(a.data());
        in.height = static_cast<int>(a.shape(0));
        in.width = static_cast<int>(a.shape(1));
        in.channels = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
        in.stride_y = a.strides(0);
        in.stride_x = a.strides(1);
        in.stride_c = a.ndim() == 3 ? a.strides(2) : a.itemsize();
        keep_.push_back(a);
        inputs_.push_back(in);
    }
}

std::vector<CodeImage>& FramesArg::get() {
    if (converted_) {
        return frames_;
    }
    converted_ = true;
    frames_.resize(inputs_.size());
    // The frames in parallel, each in one pass: contiguous data is widened straight into
    // reserved (not zero-filled) memory advised for huge pages; the copy is memory-bound, and a
    // resize() first would write every byte twice.
    tbb::parallel_for(size_t{0}, inputs_.size(), [&](size_t k) {
        const Input& in = inputs_[k];
        CodeImage& f = frames_[k];
        f.width = in.width;
        f.height = in.height;
        f.channels = in.channels;
        f.bits = in.bits;
        const size_t n = f.pixel_count() * f.channels;
        f.data.reserve(n);
        advise_huge_pages(f.data.data(), n * sizeof(uint16_t));
        const std::ptrdiff_t item = in.bits == 8 ? 1 : 2;
        const bool contiguous = in.stride_c == item && in.stride_x == item * in.channels &&
                                in.stride_y == in.stride_x * in.width;
        if (contiguous && in.bits == 8) {
            const auto* s = reinterpret_cast<const uint8_t*>(in.data);
            f.data.insert(f.data.end(), s, s + n);
            return;
        }
        if (contiguous) {
            const auto* s = reinterpret_cast<const uint16_t*>(in.data);
            f.data.insert(f.data.end(), s, s + n);
            return;
        }
        f.data.resize(n);
        uint16_t* dst = f.data.data();
        for (int y = 0; y < f.height; ++y) {
            for (int x = 0; x < f.width; ++x) {
                const char* px = in.data + y * in.stride_y + x * in.stride_x;
                for (int c = 0; c < f.channels; ++c) {
                    const char* v = px + c * in.stride_c;
                    if (in.bits == 8) {
                        *dst++ = *reinterpret_cast<const uint8_t*>(v);
                    } else {
                        uint16_t u;
                        std::memcpy(&u, v, sizeof u);
                        *dst++ = u;
                    }
                }
            }
        }
    });
    return frames_;
}

std::vector<CodeView> FramesArg::views() {
    std::vector<CodeView> out;
    for (const Input& in : inputs_) {
        const std::ptrdiff_t item = in.bits == 8 ? 1 : 2;
        const bool contiguous = in.stride_c == item && in.stride_x == item * in.channels &&
                                in.stride_y == in.stride_x * in.width;
        if (!contiguous) {
            out.clear();
            for (const CodeImage& f : get()) {
                out.push_back(CodeView::of(f));
            }
            return out;
        }
        CodeView v;
        v.width = in.width;
        v.height = in.height;
        v.channels = in.channels;
        v.bits = in.bits;
        v.size = v.pixel_count() * static_cast<size_t>(in.channels);
        if (in.bits == 8) {
            v.codes8 = reinterpret_cast<const uint8_t*>(in.data);
        } else {
            v.codes16 = reinterpret_cast<const uint16_t*>(in.data);
        }
        out.push_back(v);
    }
    return out;
}

py::array codes_to_array(CodeImage&& codes) {
    const std::vector<py::ssize_t> shape{codes.height, codes.width, codes.channels};
    if (codes.bits == 8) {
        py::array_t<uint8_t> out(shape);
        uint8_t* dst = out.mutable_data();
        const size_t n = codes.data.size();
        {
            py::gil_scoped_release release;
            for (size_t i = 0; i < n; ++i) {
                dst[i] = static_cast<uint8_t>(codes.data[i]);
            }
        }
        return out;
    }
    auto owned = std::make_unique<OwnedCodes>(OwnedCodes{std::move(codes)});
    const CodeImage& c = owned->codes;
    const auto item = static_cast<py::ssize_t>(sizeof(uint16_t));
    const std::vector<py::ssize_t> strides{item * c.width * c.channels, item * c.channels, item};
    if (c.data.empty()) {
        return py::array(py::dtype::of<uint16_t>(), shape, strides);
    }
    const uint16_t* data = c.data.data();
    PyObject* capsule = PyCapsule_New(owned.get(), kCodesCapsule, [](PyObject* cap) {
        delete static_cast<OwnedCodes*>(PyCapsule_GetPointer(cap, kCodesCapsule));
    });
    if (capsule == nullptr) {
        throw py::error_already_set();
    }
    owned.release();
    return py::array(py::dtype::of<uint16_t>(),
                     shape,
                     strides,
                     data,
                     py::reinterpret_steal<py::object>(capsule));
}

// --- Metadata -------------------------------------------------------------------------------

py::dict metadata_to_dict(const Metadata& m) {
    py::dict d;
    for (const auto& [key, value] : m.entries()) {
        const bool repeated = key == kMetaHeaderLine || m.find_all(key).size() > 1;
        if (!repeated) {
            d[py::str(key)] = value;
            continue;
        }
        if (!d.contains(key)) {
            d[py::str(key)] = py::list();
        }
        d[py::str(key)].cast<py::list>().append(value);
    }
    return d;
}

Metadata metadata_from_dict(const py::handle& obj) {
    Metadata m;
    if (obj.is_none()) {
        return m;
    }
    if (!py::isinstance<py::dict>(obj)) {
        type_error("metadata: expected a dict of str to str (or list of str), got " +
                   type_name(obj));
    }
    auto as_text = [](const py::handle& key, const py::handle& v) -> std::string {
        if (py::isinstance<py::str>(v)) {
            return v.cast<std::string>();
        }
        if (py::isinstance<py::bool_>(v) ||
            !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))) {
            type_error("metadata['" + py::str(key).cast<std::string>() +
                       "']: expected str, a number, or a list of str, got " + type_name(v));
        }
        return py::repr(v).cast<std::string>();
    };
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(obj)) {
        if (!py::isinstance<py::str>(key)) {
            type_error("metadata: keys must be str, got " + type_name(key));
        }
        const std::string k = key.cast<std::string>();
        if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
            for (const py::handle v : py::reinterpret_borrow<py::sequence>(value)) {
                m.add(k, as_text(key, v));
            }
        } else {
            m.add(k, as_text(key, value));
        }
    }
    return m;
}

// --- Sequences ------------------------------------------------------------------------------

std::vector<double> to_doubles(const py::handle& obj, const char* what) {
    if (py::isinstance<py::str>(obj)) {
        type_error(std::string(what) + ": expected a sequence of numbers, got str");
    }
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a) {
        PyErr_Clear();
        type_error(std::string(what) + ": expected a sequence of numbers, got " + type_name(obj));
    }
    if (a.ndim() != 1) {
        value_error(std::string(what) + ": expected a 1-D sequence of numbers, got shape " +
                    shape_string(a));
    }
    return std::vector<double>(a.data(), a.data() + a.size());
}

std::string to_path(const py::handle& obj, const char* what) {
    if (py::isinstance<py::str>(obj)) {
        return obj.cast<std::string>();
    }
    py::object fspath = py::module_::import("os").attr("fspath");
    py::object p;
    try {
        p = fspath(obj);
    } catch (py::error_already_set&) {
        type_error(std::string(what) + ": expected a path (str or os.PathLike), got " +
                   type_name(obj));
    }
    if (!py::isinstance<py::str>(p)) {
        type_error(std::string(what) + ": expected a str path, got " + type_name(p));
    }
    return p.cast<std::string>();
}

std::vector<std::string> to_paths(const py::handle& obj, const char* what) {
    if (py::isinstance<py::str>(obj) || !py::isinstance<py::sequence>(obj)) {
        type_error(std::string(what) + ": expected a list of paths, got " + type_name(obj));
    }
    std::vector<std::string> out;
    for (const py::handle item : py::reinterpret_borrow<py::sequence>(obj)) {
        out.push_back(to_path(item, what));
    }
    return out;
}

py::array_t<double> to_array(const std::vector<double>& v) {
    py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

// --- Progress -------------------------------------------------------------------------------

struct Progress::State {
    py::object callable;
    std::atomic<bool>* cancel = nullptr;
    std::mutex mu;
    double last = -1.0;
    bool failed = false;
    std::optional<py::error_already_set> error;
};

Progress::Progress(const py::handle& callable, std::atomic<bool>* cancel) {
    if (callable.is_none()) {
        return;
    }
    if (!PyCallable_Check(callable.ptr())) {
        type_error("progress: expected a callable taking the fraction done, got " +
                   type_name(callable));
    }
    state_ = std::make_shared<State>();
    state_->callable = py::reinterpret_borrow<py::object>(callable);
    state_->cancel = cancel;
}

Progress::~Progress() = default;

void Progress::report(double fraction) {
    State& s = *state_;
    {
        std::lock_guard<std::mutex> lock(s.mu);
        if (s.failed || fraction <= s.last || (fraction < 1.0 && fraction - s.last < 1e-3)) {
            return;
        }
        s.last = fraction;
    }
    py::gil_scoped_acquire gil;
    try {
        s.callable(fraction);
    } catch (py::error_already_set& e) {
        std::lock_guard<std::mutex> lock(s.mu);
        s.failed = true;
        s.error.emplace(std::move(e));
        if (s.cancel != nullptr) {
            s.cancel->store(true);
        }
    }
}

ProgressFn Progress::fn() {
    if (!state_) {
        return {};
    }
    // A raw pointer: the library's copies of the function must not own Python objects (they
    // may be destroyed without the GIL); *this outlives the call.
    Progress* self = this;
    return [self](double f) { self->report(f); };
}

StageProgressFn Progress::stage_fn(std::vector<std::pair<std::string, double>> stage_weights) {
    if (!state_) {
        return {};
    }
    double total = 0;
    for (const auto& s : stage_weights) {
        total += s.second;
    }
    Progress* self = this;
    return [self, stages = std::move(stage_weights), total](std::string_view stage, double f) {
        double offset = 0;
        for (const auto& [name, weight] : stages) {
            if (name == stage) {
                self->report((offset + std::clamp(f, 0.0, 1.0) * weight) / total);
                return;
            }
            offset += weight;
        }
    };
}

void Progress::rethrow() {
    if (state_ && state_->error) {
        py::error_already_set e = *state_->error;
        state_->error.reset();
        throw e;
    }
}

// --- Cancellable calls ----------------------------------------------------------------------

namespace detail {

void run_polling(const std::function<void()>& body, std::atomic<bool>* cancel) {
    if (PyThread_get_thread_ident() != g_main_thread) {
        py::gil_scoped_release release;
        body();
        return;
    }
    std::mutex mu;
    std::condition_variable cv;
    bool done = false;
    std::exception_ptr failure;
    std::optional<py::error_already_set> interrupt;
    {
        py::gil_scoped_release release;
        std::thread worker([&] {
            try {
                body();
            } catch (...) {
                failure = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(mu);
            done = true;
            cv.notify_all();
        });
        std::unique_lock<std::mutex> lock(mu);
        while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
            if (interrupt) {
                continue;
            }
            lock.unlock();
            {
                py::gil_scoped_acquire gil;
                if (PyErr_CheckSignals() != 0) {
                    interrupt.emplace();
                    if (cancel != nullptr) {
                        cancel->store(true);
                    }
                }
            }
            lock.lock();
        }
        lock.unlock();
        worker.join();
    }
    if (failure) {
        std::rethrow_exception(failure);
    }
    if (interrupt) {
        py::error_already_set e = *interrupt;
        interrupt.reset();
        throw e;
    }
    if (PyErr_CheckSignals() != 0) {
        throw py::error_already_set();
    }
}

}  // namespace detail

}  // namespace hdr::python
