// SPDX-License-Identifier: MIT
#include "hdr/pipeline/light_probe.h"

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"

#include "support/test_support.h"

namespace hdr::pipeline {
namespace {

using Eigen::Vector3f;
using render::LightProbe;
using render::ProbeMapping;

TEST(ReadLightProbe, TellsTheMappingFromTheFileAndNamesBadFiles) {
    const std::string path = test::shared_data("probes/grace_probe.hdr");
    auto loaded = read_light_probe(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error();
    EXPECT_EQ(loaded->mapping(), ProbeMapping::kAngular);
    auto im = io::read_image(path);
    ASSERT_TRUE(im.ok());
    auto made = LightProbe::create(*im, ProbeMapping::kAngular, path);
    ASSERT_TRUE(made.ok());
    EXPECT_EQ(loaded->mean_radiance(), made->mean_radiance());
    for (const Vector3f& d : {Vector3f(0, 1, 0), Vector3f(1, 0, 0), Vector3f(0, 0, -1)}) {
        EXPECT_EQ(loaded->eval(d), made->eval(d));
    }
    test::TempDir dir;
    auto missing = read_light_probe(dir.file("nope.hdr"));
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("nope.hdr"), std::string::npos);
    const std::string strip = dir.file("strip.exr");  // 3:1, neither mapping
    ASSERT_TRUE(io::write_image(strip, Image(48, 16, 3)).ok());
    auto bad = read_light_probe(strip);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("strip.exr"), std::string::npos) << bad.error();
}

}  // namespace
}  // namespace hdr::pipeline
