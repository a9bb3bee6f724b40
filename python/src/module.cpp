// SPDX-License-Identifier: MIT
// The extension module libhdr._libhdr; python/libhdr/__init__.py re-exports it as `libhdr`.

#include "hdr/core/version.h"

#include "common.h"

namespace {

const char* const kModuleDoc = R"(libhdr: HDR imaging from Python (the C++ library libhdr).

Images are NumPy arrays: float32, shape (H, W, C), C-contiguous, RGB(A) order. Arrays returned
by libhdr own their pixels (no copy); handed back unsliced they are read in place, other
float32 arrays are copied once. Frames for merging and calibration are uint8 or uint16 arrays
(the dtype is the bit depth). Metadata is a dict of str.

Errors are exceptions carrying the library's message (which names the file and the fault):
FileNotFoundError for a missing file, OSError for other I/O failures, ValueError for corrupt or
unsupported files and for invalid data or arguments, NotConvergedError (a RuntimeError) when a
solver leaves no usable result. Each carries ``code``, the library's ErrorCode name
("io_error", "corrupt_data", "invalid_data", "invalid_argument", "unsupported",
"not_converged", "internal"). A wrong dtype is a TypeError naming the expected one.

Every call that takes more than microseconds releases the GIL, so threads run in parallel;
``threads=`` bounds the library's own worker threads (0 = all cores). ``progress=callable``
gets the fraction done (called from worker threads, with the GIL). Ctrl-C: render() stops
within a row of tiles; the other calls cannot be cancelled by the C++ library, so
KeyboardInterrupt is raised as soon as they return and their result is dropped.

Functions: read, write, read_codes, exposures_from_exif, exposure_info, recover_response,
merge, merge_files, align, tonemap_linear, tonemap_ward, render; submodules mie (sphere,
sphere_physical) and media (milk, water, ice).)";

}  // namespace

PYBIND11_MODULE(_libhdr, m) {
    namespace py = pybind11;
    using namespace hdr::python;
    // The docstrings open with a Python signature line ("name(args)\n--\n"), which CPython turns
    // into __text_signature__ (inspect.signature, help()); pybind11's C++-typed one would read
    // "frames: handle". Types are in the .pyi stubs.
    py::options options;
    options.disable_function_signatures();
    m.doc() = kModuleDoc;
    m.attr("__version__") = hdr::version_string();
    register_exceptions(m);
    register_io(m);
    register_merge(m);
    register_tonemap(m);
    register_render(m);
    py::module_ mie = m.def_submodule(
        "mie",
        "Lorenz-Mie theory for one sphere (hdr::mie). Indices are n + 1j*k with k >= 0 "
        "absorbing (Bohren & Huffman's exp(-i omega t) convention).");
    register_mie(mie);
    py::module_ media = m.def_submodule(
        "media",
        "Bulk optical properties of milk, natural waters and ice from their composition "
        "(hdr::media; Frisvad, Christensen & Jensen 2007).");
    register_media(media);
    py::module_ testing = m.def_submodule("_testing", "Test and benchmark hooks (not API).");
    register_testing(testing);
}
