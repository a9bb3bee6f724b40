// SPDX-License-Identifier: MIT
#include "hdr/response/response_curve.h"

#include <cmath>

#include <gtest/gtest.h>

namespace hdr::response {
namespace {

TEST(ResponseCurve, LinearIsLnOfRelativeCode) {
    const ResponseCurve lin = ResponseCurve::linear(256);
    EXPECT_DOUBLE_EQ(lin.g[0][255], 0.0);
    EXPECT_DOUBLE_EQ(lin.g[1][51], std::log(51.0 / 255.0));
    EXPECT_DOUBLE_EQ(lin.g[2][0], std::log(0.5 / 255.0));
    EXPECT_TRUE(lin.validate().ok());
}

TEST(ResponseCurve, ValidateRejectsMalformedCurvesAsBadData) {
    ResponseCurve short_channel = ResponseCurve::linear(256);
    short_channel.g[2].pop_back();
    ResponseCurve not_finite = ResponseCurve::linear(256);
    not_finite.g[1][7] = std::nan("");
    ResponseCurve one_level = ResponseCurve::linear(256);
    one_level.levels = 1;
    for (const ResponseCurve& c : {short_channel, not_finite, one_level}) {
        Result<void> v = c.validate();
        ASSERT_FALSE(v.ok());
        EXPECT_EQ(v.error().code, ErrorCode::kInvalidData) << v.error();
    }
}

}  // namespace
}  // namespace hdr::response
