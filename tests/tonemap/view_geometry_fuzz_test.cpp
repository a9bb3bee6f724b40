// SPDX-License-Identifier: MIT
// Regressions found by tests/fuzz/view_fuzz (the VIEW= parser of the Ward operator): a
// perspective view of 180° or more, and one just under 180°, made 2 tan(a/2) / 1° exceed an int
// in the foveal sample count (undefined behaviour; on x86 the grid silently became 2 x 2).

#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "tonemap/ward_impl.h"

namespace hdr::tonemap {
namespace {

TEST(WardViewFuzzRegression, PerspectiveViewOf180DegreesIsEqualAngle) {
    // The fuzzer's input: no -vt option (so Radiance's default -vtv) and -vh 180 -vv 180.
    const std::string v = "\376\377\377\371 -vh 180 -vv 180 -v\225 0 0 0";
    auto g = detail::view_geometry(257, 257, &v, std::nullopt);
    ASSERT_TRUE(g.ok()) << g.error();
    EXPECT_FALSE(g->perspective);
    EXPECT_EQ(g->type, 'a');  // as a fov_degrees of 180° or more
    EXPECT_EQ(g->fvx, 180);   // an angle across: 180 samples of 1°
    EXPECT_EQ(g->fvy, 180);
}

TEST(WardViewFuzzRegression, NearlyFlatPerspectiveViewClampsToThePicture) {
    const std::string v = "-vtv -vh 179.9999999 -vv 179.9999999";
    auto g = detail::view_geometry(300, 200, &v, std::nullopt);
    ASSERT_TRUE(g.ok()) << g.error();
    EXPECT_TRUE(g->perspective);
    EXPECT_EQ(g->fvx, 300);  // 2 tan(89.99999995°) / 1° ~ 7e10 samples, clamped to the width
    EXPECT_EQ(g->fvy, 200);
}

}  // namespace
}  // namespace hdr::tonemap
