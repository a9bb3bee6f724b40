// SPDX-License-Identifier: MIT
// libhdr.read / write / read_codes / exposures_from_exif / exposure_info (hdr/io).

#include "hdr/io/exif.h"
#include "hdr/io/image_io.h"
#include "hdr/io/ldr.h"

#include "common.h"

namespace hdr::python {
namespace {

const char* const kReadDoc = R"(read(path)
--

Reads the image file ``path`` (str or os.PathLike): Radiance .hdr/.pic (RGBE and XYZE), OpenEXR .exr, .pfm, and 8/16-bit
.png, .jpg/.jpeg, .tif/.tiff (the format comes from the extension; hdr::io::read_image).

Returns ``(image, metadata)``: ``image`` is a float32 array of shape (H, W, C), C-contiguous,
RGB(A) order (never BGR), that owns the decoded pixels (no copy is made). LDR files decode to
code value / (2**bits - 1), without linearisation (see ``read_codes`` for the integers).
Radiance files follow Ward's decoding, (M + 0.5) / 256 * 2**(E - 128), and their EXPOSURE is
divided out (its product is ``metadata['exposure']``). ``metadata`` is a dict of str to str:
"exposure", "primaries", "view", "software", ... and "header_line" (always a list of str).

Raises FileNotFoundError for a missing file, OSError for other I/O failures, ValueError for an
unknown extension or a corrupt or unsupported file (the message names the file and the fault).
The GIL is released while reading.)";

const char* const kWriteDoc =
    R"(write(path, image, metadata=None, *, half=None, compression=None, bits=None, quality=None)
--

Writes ``image`` (float32, (H, W) or (H, W, C)) in the format of ``path``'s extension,
atomically: a temporary file is renamed into place, so a failure leaves no partial file and
never clobbers an existing one (hdr::io::write_image).

Channels: EXR, PNG and TIFF take 1, 3 or 4; PFM and JPEG 1 or 3, RGBE 3 (alpha is dropped,
grey is replicated). LDR formats take values in [0, 1] (clamped, rounded to the nearest code).

Options (each only for the formats it applies to; giving one for another format raises
ValueError rather than being ignored):
  half         .exr: store 16-bit half floats (default True) or 32-bit floats (False).
  compression  .exr: "none", "rle", "zips", "zip" (default), "piz", "pxr24", "b44", "b44a",
               "dwaa", "dwab".
  bits         .png/.tif: 8 (default) or 16 bits per channel.
  quality      .jpg: 1..100 (default 95).

``metadata`` (a dict as returned by ``read``) goes into the file's header where the format
holds it (Radiance header lines and keys, EXR attributes). Passing non-empty metadata copies
the pixels once (an array that shares a libhdr image is never modified).)";

const char* const kReadCodesDoc = R"(read_codes(path)
--

Reads the 8- or 16-bit PNG, JPEG or TIFF ``path`` as its integer code values (hdr::io::read_ldr), RGB
order: a uint8 (8-bit files) or uint16 (16-bit files) array of shape (H, W, C). These are the
frames ``merge`` and ``recover_response`` take.)";

const char* const kExposuresDoc = R"(exposures_from_exif(paths)
--

The relative exposure value of each file of ``paths`` from its EXIF (exiv2): e_k = t_k * (ISO_k / ISO_0) *
(N_0 / N_k)**2, i.e. seconds at the first frame's ISO and aperture (equal to the shutter time
when those do not change). Raises ValueError naming the file for a missing ExposureTime,
contradictory tags or duplicate exposures, OSError for an unreadable file.)";

const char* const kExposureInfoDoc = R"(exposure_info(path)
--

What the EXIF of ``path`` says about its exposure: "exposure_time" (s), "f_number", "iso",
"iso_tag" (the exiv2 key it came from, e.g. the Canon maker note's), "shutter_speed_apex",
"aperture_apex" (APEX values, kept to cross-check the direct tags). Missing tags are None; a file
without EXIF gives all None. OSError when exiv2 cannot open or parse the file.)";

py::object optional(const std::optional<double>& v) {
    return v ? py::object(py::float_(*v)) : py::object(py::none());
}

}  // namespace

void register_io(py::module_& m) {
    m.def(
        "read",
        [](const py::object& path_obj) {
            const std::string path = to_path(path_obj, "path");
            Image im = unwrap(run_released([&] { return io::read_image(path); }), path);
            py::dict md = metadata_to_dict(im.metadata());
            return py::make_tuple(image_to_array(std::move(im)), md);
        },
        py::arg("path"),
        kReadDoc);

    m.def(
        "write",
        [](const py::object& path_obj,
           const py::handle& image,
           const py::handle& metadata,
           std::optional<bool> half,
           std::optional<std::string> compression,
           std::optional<int> bits,
           std::optional<int> quality) {
            const std::string path = to_path(path_obj, "path");
            const io::FileFormat format = unwrap(io::format_from_extension(path));
            auto refuse = [&](const char* option, const char* formats) {
                value_error(std::string(option) + " applies to " + formats + " only, not to " +
                            io::to_string(format) + " (" + path + ")");
            };
            io::WriteOptions options;
            if (half) {
                if (format != io::FileFormat::kExr) {
                    refuse("half", ".exr");
                }
                options.half = *half;
            }
            if (compression) {
                if (format != io::FileFormat::kExr) {
                    refuse("compression", ".exr");
                }
                options.exr_compression = unwrap(io::parse_exr_compression(*compression), "");
            }
            if (bits) {
                if (format != io::FileFormat::kPng && format != io::FileFormat::kTiff) {
                    refuse("bits", ".png and .tif");
                }
                options.bits = *bits;
            }
            if (quality) {
                if (format != io::FileFormat::kJpeg) {
                    refuse("quality", ".jpg");
                }
                options.jpeg_quality = *quality;
            }
            unwrap(options.validate());
            ImageArg in(image, "image");
            in.set_metadata(metadata_from_dict(metadata));
            unwrap(run_released([&] {
                       return in.copies() ? io::write_image(path, in.take(), options)
                                          : io::write_image(path, in.get(), options);
                   }),
                   path);
        },
        py::arg("path"),
        py::arg("image"),
        py::arg("metadata") = py::none(),
        py::kw_only(),
        py::arg("half") = py::none(),
        py::arg("compression") = py::none(),
        py::arg("bits") = py::none(),
        py::arg("quality") = py::none(),
        kWriteDoc);

    m.def(
        "read_codes",
        [](const py::object& path_obj) {
            const std::string path = to_path(path_obj, "path");
            CodeImage codes = unwrap(run_released([&] { return io::read_ldr(path); }), path);
            return codes_to_array(std::move(codes));
        },
        py::arg("path"),
        kReadCodesDoc);

    m.def(
        "exposures_from_exif",
        [](const py::handle& paths_obj) {
            const std::vector<std::string> paths = to_paths(paths_obj, "paths");
            Result<std::vector<double>> r =
                run_released([&] { return io::exposures_from_exif(paths); });
            if (!r.ok()) {
                throw_error(r.error(), paths);
            }
            return *r;
        },
        py::arg("paths"),
        kExposuresDoc);

    m.def(
        "exposure_info",
        [](const py::object& path_obj) {
            const std::string path = to_path(path_obj, "path");
            io::ExposureInfo e =
                unwrap(run_released([&] { return io::read_exposure_info(path); }), path);
            py::dict d;
            d["exposure_time"] = optional(e.exposure_time);
            d["f_number"] = optional(e.f_number);
            d["iso"] = optional(e.iso);
            d["iso_tag"] = e.iso_tag;
            d["shutter_speed_apex"] = optional(e.shutter_speed_apex);
            d["aperture_apex"] = optional(e.aperture_apex);
            return d;
        },
        py::arg("path"),
        kExposureInfoDoc);
}

}  // namespace hdr::python
