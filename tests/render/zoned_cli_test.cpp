// SPDX-License-Identifier: MIT
// hdr-render --zoned-similarity [--zoned-depth D]: the render records its depth with the
// image, the slab mode takes it, and the flags that cannot act with it are refused.

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "hdr/io/image_io.h"
#include "hdr/render/renderer.h"

#include "support/test_support.h"

namespace {

#ifdef HDR_RENDER_EXE

using hdr::test::CliRun;

CliRun run(const std::string& args) {
    return hdr::test::run_tool(HDR_RENDER_EXE, args);
}

TEST(RenderCli, ZonedSimilarityFlags) {
    hdr::test::TempDir dir;
    CliRun r =
        run("--scene box --medium hg --sigma-s 20 --sigma-a 0.01 --g 0.9 --size 8x8 "
            "--spp 2 --zoned-similarity --zoned-depth 3 -q -o " +
            dir.file("z.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    auto im = hdr::io::read_image(dir.file("z.exr"));
    ASSERT_TRUE(im.ok());
    auto prov = hdr::render::render_provenance(im->metadata());
    ASSERT_TRUE(prov.has_value());
    EXPECT_NE(prov->scene.find("zoned_similarity=3"), std::string::npos) << prov->scene;

    // The slab mode: a slab thinner than 2 D transport mean free paths is the exact estimator.
    const std::string slab =
        "--scene slab --json --albedo 0.99 --tau 4 --g 0.9 --n-rel 1.3 "
        "--spp 2000 -q";
    CliRun exact = run(slab);
    CliRun zoned = run(slab + " --zoned-similarity");
    ASSERT_EQ(exact.code, 0) << exact.out;
    ASSERT_EQ(zoned.code, 0) << zoned.out;
    EXPECT_EQ(exact.out, zoned.out);

    const std::string out = " -o " + dir.file("x.exr");
    const hdr::test::UsageCase cases[] = {
        {"--scene sphere --medium milk --zoned-depth 2" + out,
         "--zoned-depth does not apply without --zoned-similarity"},
        {"--scene slab --json --spp 100 --zoned-depth 2",
         "--zoned-depth does not apply without --zoned-similarity"},
        {"--scene sphere --medium milk --zoned-similarity --similarity" + out,
         "--similarity does not apply with --zoned-similarity"},
        {"--scene sphere --medium milk --zoned-similarity --bssrdf" + out,
         "--bssrdf does not apply with --zoned-similarity"},
        {"--scene sphere --medium hg --zoned-similarity --zoned-depth -1 --size 8x8" + out,
         "zoned-similarity depth must be >= 0"},
        {"--combine a.exr b.exr --zoned-similarity" + out,
         "--zoned-similarity does not apply to --combine"},
    };
    hdr::test::expect_usage_errors(HDR_RENDER_EXE, cases);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

#endif

}  // namespace
