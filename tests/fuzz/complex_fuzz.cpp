// SPDX-License-Identifier: MIT
// libFuzzer target: parse arbitrary text as a complex refractive index
// (hdr::mie::parse_complex, what mie-props --index reads). When it parses, the value must be
// finite and its exact text in every form the grammar allows ("RE+IMi", "RE-IMj", "IMi", "RE",
// with surrounding spaces) must parse back to the same value, bit for bit (signed zeros too).

#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hdr/mie/complex_parse.h"

#include "fuzz_support.h"
#include "text_format.h"

namespace {

bool same(double a, double b) {
    return a == b && std::signbit(a) == std::signbit(b);
}

void expect_parses_to(const std::string& text, std::complex<double> want) {
    auto got = hdr::mie::parse_complex(text);
    if (!got.ok()) {
        hdr::fuzz::fail("'" + text +
                        "' (written from a parsed value) does not parse: " + got.error().message);
    }
    if (!same(got->real(), want.real()) || !same(got->imag(), want.imag())) {
        hdr::fuzz::fail("'" + text + "' parses to " + hdr::fuzz::exact_decimal(got->real()) + ", " +
                        hdr::fuzz::exact_decimal(got->imag()));
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto v = hdr::mie::parse_complex(text);
    if (!v.ok()) {
        if (v.error().code != hdr::ErrorCode::kInvalidArgument) {
            hdr::fuzz::fail("parse_complex failed with an unexpected code");
        }
        return 0;
    }
    const double re = v->real();
    const double im = v->imag();
    if (!std::isfinite(re) || !std::isfinite(im)) {
        hdr::fuzz::fail("parse_complex returned a value that is not finite");
    }
    const std::string re_text = hdr::fuzz::exact_decimal(re);
    const std::string im_text = hdr::fuzz::exact_decimal(std::abs(im));
    const char* sign = std::signbit(im) ? "-" : "+";
    expect_parses_to(re_text + sign + im_text + "i", *v);
    expect_parses_to(" " + re_text + sign + im_text + "J ", *v);
    if (re == 0.0 && !std::signbit(re)) {
        expect_parses_to((std::signbit(im) ? "-" : "") + im_text + "i", *v);
    }
    if (im == 0.0 && !std::signbit(im)) {
        expect_parses_to(re_text, *v);
    }
    return 0;
}
