// SPDX-License-Identifier: MIT
// Issue #20 in the renderer: sizes bounded with the memory they need, allocation failure as an
// Error, progress of the slab estimate, and the record (scene, sample ranges) that lets
// combine_partial_renders refuse parts that are not of one render.
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "hdr/render/renderer.h"

#include "support/test_support.h"

namespace hdr::render {
namespace {

Scene small_scene() {
    Scene s;
    s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
    s.body.medium = std::make_shared<Medium>(Medium::grey(2.0f, 0.1f, 0.6f));
    s.body.ior = 1.3f;
    s.body.shape.kind = ShapeKind::kSphere;
    s.body.shape.radius = 1.0f;
    s.camera.eye = Eigen::Vector3f(0.0f, 0.5f, 4.0f);
    s.camera.target = Eigen::Vector3f::Zero();
    s.camera.vfov_deg = 35.0f;
    return s;
}

TEST(RenderLimits, SizesAreBoundedWithTheirMemory) {
    RenderParams p;
    p.width = 640;
    p.height = 480;
    EXPECT_EQ(p.estimated_bytes(), 640u * 480u * 12u);
    EXPECT_TRUE(p.validate().ok());
    p.width = p.height = 100000;
    EXPECT_EQ(p.estimated_bytes(), 120'000'000'000ULL);
    test::expect_error(p.validate(),
                       ErrorCode::kInvalidArgument,
                       "render",
                       "image size 100000x100000 is too large (120 GB of float RGB); at most "
                       "65536 per side");
    p.width = p.height = kMaxRenderSide;
    EXPECT_TRUE(p.validate().ok());
    p.tile_size = 1;  // 2^32 tiles do not fit the tile index
    test::expect_error(p.validate(), ErrorCode::kInvalidArgument, "render", "too many tiles");
    p = RenderParams{};
    p.scene_label = "two\nlines";
    EXPECT_EQ(p.validate().error().code, ErrorCode::kInvalidArgument);
}

TEST(RenderLimits, AllocationFailureIsAnError) {
    // 65536² float RGB is 51.5 GB: beyond this machine's memory, the allocation fails at once
    // under Linux's heuristic overcommit (mode 0), and render() must say so instead of letting
    // std::bad_alloc escape (hdr-render aborted with exit 134).
    std::ifstream mode("/proc/sys/vm/overcommit_memory");
    int overcommit = -1;
    mode >> overcommit;
    const double phys = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGE_SIZE);
    if (overcommit != 0 || phys > 40e9) {
        GTEST_SKIP() << "needs heuristic overcommit and less than 40 GB of memory";
    }
    RenderParams p;
    p.width = p.height = kMaxRenderSide;
    p.spp = 1;
    bool called = false;
    auto r = render(small_scene(), p, [&](double) { called = true; });
    test::expect_error(r, ErrorCode::kInvalidArgument, "render", "cannot allocate");
    EXPECT_NE(r.error().message.find("51.5 GB"), std::string::npos) << r.error();
    EXPECT_FALSE(called);
}

TEST(RenderProvenance, RendersRecordTheirSceneAndSamples) {
    RenderParams p;
    p.width = 6;
    p.height = 4;
    p.spp = 3;
    p.first_sample = 5;
    p.seed = 11;
    p.scene_label = "scene=sphere medium=grey";
    auto r = render(small_scene(), p);
    ASSERT_TRUE(r.ok()) << r.error();
    auto prov = render_provenance(r->image.metadata());
    ASSERT_TRUE(prov.has_value());
    EXPECT_EQ(*prov, (RenderProvenance{"scene=sphere medium=grey", {{11, 5, 3}}}));
    // As header lines, which .exr and .hdr both keep.
    const std::vector<std::string> lines = r->image.metadata().find_all(kMetaHeaderLine);
    EXPECT_NE(std::find(lines.begin(), lines.end(), "RENDER_SAMPLES=11:5+3"), lines.end());
    EXPECT_NE(std::find(lines.begin(), lines.end(), "RENDER_SCENE=scene=sphere medium=grey"),
              lines.end());
}

TEST(RenderProvenance, RoundTripsAndRejectsGarbage) {
    Metadata m;
    m.add(kMetaHeaderLine, "kept");
    const RenderProvenance p{"a b", {{1, 0, 4}, {18446744073709551615ULL, 7, 2}}};
    set_render_provenance(m, p);
    set_render_provenance(m, p);  // replaces, does not repeat
    EXPECT_EQ(m.find_all(kMetaHeaderLine).size(), 3u);
    EXPECT_EQ(m.find_all(kMetaHeaderLine)[0], "kept");
    EXPECT_EQ(render_provenance(m), p);
    EXPECT_EQ(render_provenance(Metadata{}), std::nullopt);
    for (const char* bad : {"RENDER_SAMPLES=",
                            "RENDER_SAMPLES=1:2",
                            "RENDER_SAMPLES=1:2+0",
                            "RENDER_SAMPLES=1:-1+2",
                            "RENDER_SAMPLES=1:0+2,",
                            "RENDER_SAMPLES=x"}) {
        Metadata b;
        b.add(kMetaHeaderLine, bad);
        EXPECT_EQ(render_provenance(b), std::nullopt) << bad;
    }
}

// A part of `n` samples from `first` with `seed`, of scene `scene` (no rendering needed).
Image part(const std::string& scene, uint64_t seed, int64_t first, int64_t n, float value) {
    Image im(3, 2, 3, value);
    set_sample_count(im.metadata(), n);
    set_render_provenance(im.metadata(), {scene, {{seed, first, n}}});
    return im;
}

TEST(RenderProvenance, CombineRefusesPartsThatAreNotOfOneRender) {
    const std::vector<std::string> names = {"a.exr", "b.exr"};
    auto combine = [&](const Image& a, const Image& b) {
        const std::vector<Image> parts = {a, b};
        return combine_partial_renders(parts, names);
    };
    // The same samples twice (one part given twice, or under two names).
    test::expect_error(combine(part("s", 3, 0, 2, 1), part("s", 3, 0, 2, 1)),
                       ErrorCode::kInvalidData,
                       "b.exr",
                       "a.exr and b.exr hold the same samples 0..1 of seed 3");
    test::expect_error(combine(part("s", 3, 0, 4, 1), part("s", 3, 3, 4, 1)),
                       ErrorCode::kInvalidData,
                       "b.exr",
                       "the same samples 3..3 of seed 3");
    test::expect_error(combine(part("s", 3, 0, 2, 1), part("t", 3, 2, 2, 1)),
                       ErrorCode::kInvalidData,
                       "b.exr",
                       "is a render of 't', but a.exr of 's': parts of different scenes");
    Image legacy(3, 2, 3, 1.0f);
    set_sample_count(legacy.metadata(), 2);
    test::expect_error(combine(part("s", 3, 0, 2, 1), legacy),
                       ErrorCode::kInvalidData,
                       "b.exr",
                       "records no render settings");
    Image wrong = part("s", 3, 2, 2, 1);
    set_sample_count(wrong.metadata(), 5);
    test::expect_error(combine(part("s", 3, 0, 2, 1), wrong),
                       ErrorCode::kInvalidData,
                       "b.exr",
                       "sample count differs from its recorded sample ranges");
    // Disjoint ranges, or other seeds: combined, weighted by counts, ranges kept.
    auto ok = combine(part("s", 3, 0, 1, 1.0f), part("s", 3, 1, 3, 3.0f));
    ASSERT_TRUE(ok.ok()) << ok.error();
    EXPECT_FLOAT_EQ(ok->at(0, 0, 0), 2.5f);
    EXPECT_EQ(render_provenance(ok->metadata()), (RenderProvenance{"s", {{3, 0, 1}, {3, 1, 3}}}));
    ASSERT_TRUE(combine(part("s", 3, 0, 2, 1), part("s", 4, 0, 2, 1)).ok());
    // Parts that all lack the record combine on their counts alone (renders made before it).
    Image legacy2 = legacy;
    auto old = combine(legacy, legacy2);
    ASSERT_TRUE(old.ok()) << old.error();
    EXPECT_EQ(sample_count(old->metadata()), 4);
    EXPECT_EQ(render_provenance(old->metadata()), std::nullopt);
}

TEST(SlabProgress, ReportsTheFractionOfPathsAndChangesNothing) {
    SlabParams p;
    p.spp = 40000;  // 10 chunks of 4096 per face
    std::vector<double> seen;
    auto with = estimate_slab(p, [&](double f) { seen.push_back(f); });
    auto without = estimate_slab(p);
    ASSERT_TRUE(with.ok() && without.ok());
    EXPECT_EQ(with->reflectance, without->reflectance);
    EXPECT_EQ(with->transmittance, without->transmittance);
    ASSERT_GE(seen.size(), 3u);
    for (size_t i = 1; i < seen.size(); ++i) {
        EXPECT_GE(seen[i], seen[i - 1]);
    }
    EXPECT_GT(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), 1.0);
}

}  // namespace
}  // namespace hdr::render
