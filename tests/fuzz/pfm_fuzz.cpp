// SPDX-License-Identifier: MIT
// libFuzzer target: read arbitrary bytes as a PFM file; when that succeeds, write the image and
// read it back: the samples must come back bit for bit (PFM stores raw float32, and a
// big-endian file is byte-swapped losslessly), with the same shape.

#include <cstddef>
#include <cstdint>

#include "hdr/io/pfm.h"

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const hdr::fuzz::ScratchFile in("in.pfm");
    static const hdr::fuzz::ScratchFile out("out.pfm");
    auto image = hdr::io::read_pfm(in.write(data, size));
    if (!image.ok()) {
        return 0;
    }
    if (auto w = hdr::io::write_pfm(out.path(), *image); !w.ok()) {
        hdr::fuzz::fail("write_pfm refused what read_pfm returned: " + w.error().message);
    }
    auto again = hdr::io::read_pfm(out.path());
    if (!again.ok()) {
        hdr::fuzz::fail("we wrote a PFM file we cannot read back: " + again.error().message);
    }
    hdr::fuzz::require_same_pixels(*image, *again, "PFM read -> write -> read");
    return 0;
}
