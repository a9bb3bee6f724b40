// SPDX-License-Identifier: MIT
// libFuzzer target: read arbitrary bytes as an OpenEXR file through our reader (header checks,
// channel choice, data window, luminance/chroma conversion, every OpenEXR exception turned into
// an Error); when that succeeds, write the image as float32 without compression and read it
// back: the samples must come back bit for bit (half and uint widen to float exactly) with the
// same shape. A write refused as kInvalidData (metadata that cannot become its attribute) is
// allowed; any other refusal is a bug.

#include <cstddef>
#include <cstdint>

#include "hdr/io/exr.h"

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const hdr::fuzz::ScratchFile in("in.exr");
    static const hdr::fuzz::ScratchFile out("out.exr");
    auto image = hdr::io::read_exr(in.write(data, size));
    if (!image.ok()) {
        return 0;
    }
    if (image->pixel_count() > (size_t{1} << 22)) {
        return 0;  // a legal but large image (e.g. a constant-filled RLE one): skip the copy
    }
    hdr::io::WriteOptions options;
    options.half = false;
    options.exr_compression = hdr::io::ExrCompression::kNone;
    if (auto w = hdr::io::write_exr(out.path(), *image, options); !w.ok()) {
        if (w.error().code == hdr::ErrorCode::kInvalidData) {
            return 0;
        }
        hdr::fuzz::fail("write_exr refused what read_exr returned: " + w.error().message);
    }
    auto again = hdr::io::read_exr(out.path());
    if (!again.ok()) {
        hdr::fuzz::fail("we wrote an EXR file we cannot read back: " + again.error().message);
    }
    hdr::fuzz::require_same_pixels(*image, *again, "EXR read -> write (float32) -> read");
    return 0;
}
