// SPDX-License-Identifier: MIT
// hdr-render --hero-after K and --depth-window (issue #14, target 1): the exact estimator's
// efficiency options (RenderParams::hero_after, RenderParams::depth_window) from the command
// line. The tool's image is the library's render with those options, pixel for pixel; it is
// not the default's; and the flags are refused where they cannot act.

#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"
#include "hdr/render/renderer.h"

#include "support/test_support.h"

namespace {

#ifdef HDR_RENDER_EXE

using hdr::test::CliRun;

CliRun run(const std::string& args) {
    return hdr::test::run_tool(HDR_RENDER_EXE, args);
}

// A dense Henyey-Greenstein box (σ_s 20/mm: tens of scattering events per path, so both
// options act on most paths), 8×8 at 4 spp.
const std::string kScene =
    "--scene box --medium hg --sigma-s 20 --sigma-a 0.05 --g 0.8 --size 8x8 --spp 4 --seed 5 -q";

// The same render through the library: the CLI's scene (hg medium at 550 nm, ior 1.33, the
// built-in sky) and the given options.
hdr::Image library_render(int64_t hero_after, bool depth_window) {
    using namespace hdr::render;
    auto medium = Medium::create_hg({550.0f}, {20.0f}, {0.05f}, {0.8f});
    EXPECT_TRUE(medium.ok());
    const Scene scene = make_builtin_scene(SceneKind::kBox,
                                           std::make_shared<const Medium>(std::move(*medium)),
                                           1.33f,
                                           std::make_shared<const LightProbe>(builtin_sky()),
                                           1.0f,
                                           std::nullopt);
    RenderParams p;
    p.width = p.height = 8;
    p.spp = 4;
    p.seed = 5;
    p.hero_after = hero_after;
    p.depth_window = depth_window;
    auto r = render(scene, p);
    EXPECT_TRUE(r.ok()) << r.error();
    return r.ok() ? std::move(r->image) : hdr::Image();
}

TEST(RenderCli, ExactEfficiencyFlags) {
    hdr::test::TempDir dir;
    ASSERT_EQ(run(kScene + " -o " + dir.file("default.exr")).code, 0);
    CliRun h = run(kScene + " --hero-after 2 -o " + dir.file("hero.exr"));
    ASSERT_EQ(h.code, 0) << h.out;
    CliRun w = run(kScene + " --depth-window --threads 1 -o " + dir.file("window.exr"));
    ASSERT_EQ(w.code, 0) << w.out;
    auto def = hdr::io::read_image(dir.file("default.exr"));
    auto hero = hdr::io::read_image(dir.file("hero.exr"));
    auto window = hdr::io::read_image(dir.file("window.exr"));
    ASSERT_TRUE(def.ok() && hero.ok() && window.ok());
    // Each flag reaches the renderer: the image is the library's with that option (any thread
    // count gives the same pixels for a seed), and not the default's.
    EXPECT_EQ(hdr::test::max_abs_diff(*hero, library_render(2, false)), 0.0);
    EXPECT_EQ(hdr::test::max_abs_diff(*window, library_render(-1, true)), 0.0);
    EXPECT_EQ(hdr::test::max_abs_diff(*def, library_render(-1, false)), 0.0);
    EXPECT_GT(hdr::test::max_abs_diff(*hero, *def), 0.0);
    EXPECT_GT(hdr::test::max_abs_diff(*window, *def), 0.0);
    // The same seed gives the same pixels.
    ASSERT_EQ(run(kScene + " --hero-after 2 -o " + dir.file("hero2.exr")).code, 0);
    auto hero2 = hdr::io::read_image(dir.file("hero2.exr"));
    ASSERT_TRUE(hero2.ok());
    EXPECT_EQ(hdr::test::max_abs_diff(*hero, *hero2), 0.0);

    const std::string out = " -o " + dir.file("x.exr");
    const hdr::test::UsageCase cases[] = {
        {"--scene sphere --medium milk --bssrdf --hero-after 16" + out,
         "--hero-after does not apply with --bssrdf"},
        {"--scene sphere --medium milk --bssrdf --depth-window" + out,
         "--depth-window does not apply with --bssrdf"},
        {"--scene sphere --medium milk --single-wavelength --hero-after 16" + out,
         "--hero-after does not apply with --single-wavelength"},
        {"--scene sphere --medium milk --hero-after -1" + out, "--hero-after"},
        {"--scene slab --json --spp 100 --depth-window", "--depth-window does not apply"},
        {"--combine a.exr b.exr --hero-after 4" + out, "--hero-after does not apply to --combine"},
    };
    hdr::test::expect_usage_errors(HDR_RENDER_EXE, cases);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

#endif

}  // namespace
