// SPDX-License-Identifier: MIT
// libFuzzer target: read arbitrary bytes as a response CSV (hdr::pipeline::read_response_csv,
// what `hdr-merge --response-in` reads). When it reads, the curve must be valid, write back, and
// read again: c2 = read(write(c1)) within the 10 significant digits the writer keeps
// (|c2 - c1| <= 1e-9 |c1| + the smallest subnormal), and c3 = read(write(c2)) == c2 exactly.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "hdr/pipeline/response_csv.h"

#include "fuzz_support.h"

namespace {

hdr::response::ResponseCurve round_trip(const hdr::response::ResponseCurve& curve,
                                        const std::string& path) {
    if (auto w = hdr::pipeline::write_response_csv(path, curve); !w.ok()) {
        hdr::fuzz::fail("write_response_csv refused what read_response_csv returned: " +
                        w.error().message);
    }
    auto again = hdr::pipeline::read_response_csv(path);
    if (!again.ok()) {
        hdr::fuzz::fail("we wrote a response CSV we cannot read back: " + again.error().message);
    }
    if (again->levels != curve.levels) {
        hdr::fuzz::fail("the response CSV round trip changed the number of levels");
    }
    return std::move(again).value();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const hdr::fuzz::ScratchFile in("in.csv");
    static const hdr::fuzz::ScratchFile out("out.csv");
    auto curve = hdr::pipeline::read_response_csv(in.write(data, size));
    if (!curve.ok()) {
        if (curve.error().message.find(in.path()) == std::string::npos) {
            hdr::fuzz::fail("read_response_csv error does not name the file: " +
                            curve.error().message);
        }
        return 0;
    }
    if (auto v = curve->validate(); !v.ok()) {
        hdr::fuzz::fail("read_response_csv returned an invalid curve: " + v.error().message);
    }
    const hdr::response::ResponseCurve c2 = round_trip(*curve, out.path());
    const double tiny = std::numeric_limits<double>::denorm_min();
    for (size_t c = 0; c < 3; ++c) {
        for (size_t z = 0; z < curve->g[c].size(); ++z) {
            const double a = curve->g[c][z];
            const double b = c2.g[c][z];
            if (!(std::abs(a - b) <= 1e-9 * std::abs(a) + tiny)) {
                hdr::fuzz::fail("response CSV round trip moved g[" + std::to_string(c) + "][" +
                                std::to_string(z) + "] beyond 10 significant digits");
            }
        }
    }
    const hdr::response::ResponseCurve c3 = round_trip(c2, out.path());
    if (c3.g != c2.g) {
        hdr::fuzz::fail("a response CSV we wrote does not read back to the same curve");
    }
    return 0;
}
