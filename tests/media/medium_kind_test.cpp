// SPDX-License-Identifier: MIT
// The names of the built-in medium models (the lookup mie-props and hdr-render share).

#include "hdr/media/medium_kind.h"

#include <string>

#include <gtest/gtest.h>

namespace hdr::media {
namespace {

TEST(MediumKind, ParsesEachNameAndRoundTrips) {
    EXPECT_EQ(*parse_medium_kind("milk"), MediumKind::kMilk);
    EXPECT_EQ(*parse_medium_kind("water"), MediumKind::kWater);
    EXPECT_EQ(*parse_medium_kind("ice"), MediumKind::kIce);
    for (MediumKind k : {MediumKind::kMilk, MediumKind::kWater, MediumKind::kIce}) {
        EXPECT_EQ(*parse_medium_kind(to_string(k)), k);
    }
    EXPECT_EQ(medium_kind_names(), "milk, water, ice");
}

TEST(MediumKind, UnknownNameIsAnErrorListingTheValidOnes) {
    for (const char* name : {"juice", "Milk", "", "milk "}) {
        auto r = parse_medium_kind(name);
        ASSERT_FALSE(r.ok()) << name;
        EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
        EXPECT_EQ(r.error().message,
                  "unknown medium '" + std::string(name) + "' (valid: milk, water, ice)");
    }
}

}  // namespace
}  // namespace hdr::media
