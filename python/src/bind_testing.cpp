// SPDX-License-Identifier: MIT
// libhdr._testing: hooks for the tests and the benchmark, not API. Counters that show whether
// an input was copied and whether images are freed, and timings of the bare C++ calls on the
// same inputs in the same process (so that bench/bench_python.py can put the binding's cost
// beside the library's).

#include <chrono>

#include <sys/resource.h>

#include "hdr/io/image_io.h"
#include "hdr/merge/stack.h"
#include "hdr/tonemap/linear.h"
#include "hdr/tonemap/ward_histogram.h"

#include "common.h"

namespace hdr::python {
namespace {

double cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Times `f` (without the GIL): (wall seconds, process CPU seconds).
template <typename F>
py::tuple timed(F&& f) {
    double wall = 0, cpu = 0;
    bool ok = true;
    {
        py::gil_scoped_release release;
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        ok = f();
        wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        cpu = cpu_seconds() - c0;
    }
    if (!ok) {
        throw std::runtime_error("the timed C++ call failed");
    }
    return py::make_tuple(wall, cpu);
}

}  // namespace

void register_testing(py::module_& t) {
    t.doc() = "Test and benchmark hooks (not API).";
    t.def("live_images", &live_images, "Images currently owned by NumPy arrays.");
    t.def("input_copies",
          &input_copies,
          "Float images copied from NumPy arrays so far (0 more for an array that already holds "
          "a libhdr image).");

    t.def(
        "time_merge",
        [](const py::handle& frames_obj,
           const py::handle& exposures_obj,
           const py::handle& curve,
           bool from_buffers) {
            FramesArg frames(frames_obj, "frames");
            const std::vector<double> exposures = to_doubles(exposures_obj, "exposures");
            merge::StackMergeParams p;  // libhdr.merge(frames, exposures, curve)'s parameters
            p.response = merge::ResponseSource::kGiven;
            p.response_curve = curve_from_array(curve);
            // The frames' 8-bit buffers, for a C++ program that starts from them.
            std::vector<std::pair<const uint8_t*, size_t>> buffers;
            for (const py::handle f : py::reinterpret_borrow<py::sequence>(frames_obj)) {
                auto a = py::reinterpret_borrow<py::array>(f);
                if (from_buffers && (a.itemsize() != 1 || !(a.flags() & py::array::c_style))) {
                    value_error("from_buffers needs C-contiguous uint8 frames");
                }
                buffers.emplace_back(static_cast<const uint8_t*>(a.data()),
                                     static_cast<size_t>(a.size()));
            }
            {
                py::gil_scoped_release release;
                frames.get();  // converted before the clock starts
            }
            if (!from_buffers) {
                return timed([&] { return merge::merge_frames(frames.get(), exposures, p).ok(); });
            }
            const std::vector<CodeImage>& shapes = frames.get();
            return timed([&] {
                // What a C++ program holding 8-bit frames writes: one CodeView per buffer.
                std::vector<CodeView> views;
                for (size_t k = 0; k < buffers.size(); ++k) {
                    const CodeImage& s = shapes[k];
                    views.push_back({s.width,
                                     s.height,
                                     s.channels,
                                     8,
                                     buffers[k].first,
                                     nullptr,
                                     buffers[k].second});
                }
                return merge::merge_frames(std::span<const CodeView>(views), exposures, p).ok();
            });
        },
        py::arg("frames"),
        py::arg("exposures"),
        py::arg("curve"),
        py::arg("from_buffers") = false,
        "merge_frames with libhdr.merge's defaults and a given curve: (wall, cpu) seconds. The "
        "frames are converted to CodeImages before the clock starts, or with from_buffers=True "
        "read in place as CodeViews, as a C++ program starting from 8-bit buffers would.");

    t.def(
        "time_frames_conversion",
        [](const py::handle& frames_obj) {
            FramesArg frames(frames_obj, "frames");
            return timed([&] { return !frames.get().empty(); });
        },
        "The conversion of uint8/uint16 arrays to CodeImages that merge and recover_response "
        "make (the C++ API takes CodeImage, 16-bit storage): (wall, cpu) seconds.");

    t.def(
        "time_tonemap_ward",
        [](const py::handle& image, bool human) {
            ImageArg in(image, "image");
            tonemap::WardParams p;
            if (human) {
                p.human = tonemap::HumanVisibility::all();
            }
            {
                py::gil_scoped_release release;
                in.get();
            }
            return timed([&] { return tonemap::tonemap_ward(in.get(), p).ok(); });
        },
        py::arg("image"),
        py::arg("human") = false,
        "tonemap_ward(const Image&) with libhdr.tonemap_ward's defaults: (wall, cpu) seconds.");

    t.def(
        "time_tonemap_linear",
        [](const py::handle& image) {
            ImageArg in(image, "image");
            {
                py::gil_scoped_release release;
                in.get();
            }
            return timed([&] { return tonemap::tonemap_linear(in.get(), {}).ok(); });
        },
        "tonemap_linear(const Image&) with default parameters: (wall, cpu) seconds.");

    t.def(
        "time_read",
        [](const std::string& path) { return timed([&] { return io::read_image(path).ok(); }); },
        "io::read_image(path): (wall, cpu) seconds.");
}

}  // namespace hdr::python
