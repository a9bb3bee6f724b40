// SPDX-License-Identifier: MIT
// io::exposure_value (hdr/io/exif.h): H = t · ISO / N², the one place libhdr computes it.

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/io/exif.h"

namespace hdr::io {
namespace {

TEST(ExposureValue, TimesIsoOverFNumberSquared) {
    EXPECT_DOUBLE_EQ(*exposure_value(1.0, 100.0, 1.0), 100.0);
    EXPECT_DOUBLE_EQ(*exposure_value(0.25, 400.0, 2.0), 25.0);
    // The Nikon D90 stack (stacks/nikon_d90_night/README.txt): 4 s at ISO 2500 and 2 s at
    // ISO 5000, both f/16, are the same exposure; 1 s at ISO 6400 is 0.64 of it.
    const double a = *exposure_value(4.0, 2500.0, 16.0);
    const double b = *exposure_value(2.0, 5000.0, 16.0);
    const double c = *exposure_value(1.0, 6400.0, 16.0);
    EXPECT_DOUBLE_EQ(a, b);
    EXPECT_DOUBLE_EQ(c / a, 0.64);
    // One stop of aperture (N × √2) halves it.
    EXPECT_NEAR(
        *exposure_value(1.0, 100.0, 4.0) / *exposure_value(1.0, 100.0, 4.0 * std::sqrt(2.0)),
        2.0,
        1e-12);
    for (auto [t, iso, n, what] : {std::tuple{0.0, 100.0, 2.8, "exposure time (s) 0"},
                                   std::tuple{1.0, -100.0, 2.8, "ISO -100"},
                                   std::tuple{1.0, 100.0, std::nan(""), "f-number nan"}}) {
        auto r = exposure_value(t, iso, n);
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
        EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error();
    }
}

TEST(ExposureValue, RelativeExposuresAreItNormalisedToTheFirstFrame) {
    const std::vector<std::string> paths = {"a.jpg", "b.jpg"};
    ExposureInfo a;
    a.exposure_time = 0.5;
    a.iso = 100;
    a.f_number = 4.0;
    ExposureInfo b = a;
    b.iso = 400;
    b.f_number = 5.6;
    std::vector<ExposureInfo> infos = {a, b};
    auto e = relative_exposures(paths, infos);
    ASSERT_TRUE(e.ok()) << e.error();
    EXPECT_EQ((*e)[0], 0.5);  // seconds at the first frame's settings
    EXPECT_NEAR((*e)[1] / (*e)[0],
                *exposure_value(0.5, 400.0, 5.6) / *exposure_value(0.5, 100.0, 4.0),
                1e-12);
    // A time that is present but not positive: exposure_value's error, naming the file.
    infos[1].exposure_time = 0.0;
    e = relative_exposures(paths, infos);
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().message.rfind("b.jpg: exposure value: exposure time (s) 0", 0), 0u)
        << e.error();
}

}  // namespace
}  // namespace hdr::io
