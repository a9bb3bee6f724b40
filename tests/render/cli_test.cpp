// SPDX-License-Identifier: MIT
// hdr-render and hdr-convert --to-latlong/--to-angular from the command line.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hdr/io/image_io.h"
#include "hdr/io/ldr.h"
#include "hdr/render/renderer.h"

#include "support/test_support.h"

namespace {

#ifdef HDR_RENDER_EXE

using hdr::test::CliRun;

CliRun run(const std::string& args) {
    return hdr::test::run_tool(HDR_RENDER_EXE, args);
}

TEST(RenderCli, SlabJsonMatchesVanDeHulst) {
    CliRun r = run("--scene slab --albedo 0.9 --tau 2 --g 0.75 --n-rel 1 --spp 100000 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    // Progress on stderr (not a terminal here: a line per quarter), the JSON on stdout.
    EXPECT_NE(r.out.find("hdr-render: slab 50%"), std::string::npos) << r.out;
    double refl = 0, refl_se = 0, trans = 0, trans_se = 0;
    ASSERT_EQ(std::sscanf(r.out.c_str() + r.out.find('{'),
                          "{\"reflectance\": %lf, \"reflectance_se\": %lf, \"transmittance\": "
                          "%lf, \"transmittance_se\": %lf}",
                          &refl,
                          &refl_se,
                          &trans,
                          &trans_se),
              4)
        << r.out;
    EXPECT_LE(std::abs(refl - 0.09739), 3 * refl_se + 0.002);
    EXPECT_LE(std::abs(trans - 0.66096), 3 * trans_se + 0.002);
}

TEST(RenderCli, SimilarityFlagIsTheApproximation) {
    // --similarity on the thin van de Hulst slab: visibly off the exact R (0.09739), as the
    // library test documents (≈ 0.133).
    CliRun r = run("--scene slab --albedo 0.9 --tau 2 --g 0.75 --spp 20000 --json --similarity -q");
    ASSERT_EQ(r.code, 0) << r.out;
    double refl = 0;
    ASSERT_EQ(std::sscanf(r.out.c_str(), "{\"reflectance\": %lf", &refl), 1) << r.out;
    EXPECT_GT(refl, 0.12);
    hdr::test::TempDir dir;
    CliRun img =
        run("--scene box --medium hg --sigma-s 2 --sigma-a 0.05 --size 8x8 --spp 2 "
            "--similarity --single-wavelength --no-refractive-nee -q -o " +
            dir.file("s.exr"));
    EXPECT_EQ(img.code, 0) << img.out;
    EXPECT_TRUE(std::filesystem::exists(dir.file("s.exr")));
}

TEST(RenderCli, RendersAndCombinesSplitSamples) {
    hdr::test::TempDir dir;
    const std::string common =
        "--scene sphere --medium hg --sigma-s 0.2 --sigma-a 0.01 "
        "--size 24x16 --seed 3 -q ";
    ASSERT_EQ(run(common + "--spp 2 -o " + dir.file("a.exr")).code, 0);
    ASSERT_EQ(run(common + "--spp 3 --first-sample 2 -o " + dir.file("b.exr")).code, 0);
    ASSERT_EQ(run(common + "--spp 5 -o " + dir.file("whole.exr")).code, 0);
    CliRun c = run("--combine " + dir.file("a.exr") + " " + dir.file("b.exr") + " -o " +
                   dir.file("sum.exr"));
    ASSERT_EQ(c.code, 0) << c.out;
    auto sum = hdr::io::read_image(dir.file("sum.exr"));
    auto whole = hdr::io::read_image(dir.file("whole.exr"));
    ASSERT_TRUE(sum.ok() && whole.ok());
    EXPECT_EQ(hdr::render::sample_count(sum->metadata()), 5);
    EXPECT_LT(hdr::test::max_rel_diff(*sum, *whole, 1e-3), 1e-4);
    // .hdr parts keep their counts in a header line.
    ASSERT_EQ(run(common + "--spp 2 -o " + dir.file("a.hdr")).code, 0);
    auto h = hdr::io::read_image(dir.file("a.hdr"));
    ASSERT_TRUE(h.ok());
    EXPECT_EQ(hdr::render::sample_count(h->metadata()), 2);
}

TEST(RenderCli, BadInputsGiveClearErrors) {
    hdr::test::TempDir dir;
    CliRun r = run("--scene teapot -o " + dir.file("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.out.find("unknown scene 'teapot'"), std::string::npos) << r.out;
    r = run("--scene sphere --medium cream -o " + dir.file("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.out.find("unknown medium 'cream'"), std::string::npos) << r.out;
    r = run("--scene sphere --spp 0 -o " + dir.file("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.out.find("samples per pixel"), std::string::npos) << r.out;
    r = run("--scene sphere --size 0x16 -o " + dir.file("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.out.find("image size"), std::string::npos) << r.out;
    // A probe that is neither square nor 2:1.
    hdr::Image bad(30, 20, 3, 1.0f);
    ASSERT_TRUE(hdr::io::write_image(dir.file("bad.hdr"), bad).ok());
    r = run("--scene sphere --medium hg --probe " + dir.file("bad.hdr") + " -o " +
            dir.file("x.exr"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("bad.hdr"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("neither square"), std::string::npos) << r.out;
    r = run("--scene sphere --medium hg --probe " + dir.file("missing.hdr") + " -o " +
            dir.file("x.exr"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("missing.hdr"), std::string::npos) << r.out;
    r = run("--combine " + dir.file("bad.hdr") + " -o " + dir.file("y.exr"));
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.out.find("sample count"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

// Issue #20: a flag acts or is refused, naming it (exit 1, nothing written).
TEST(RenderCli, FlagsThatDoNotActAreRefused) {
    hdr::test::TempDir dir;
    const std::string out = " -o " + dir.file("x.exr");

    const hdr::test::UsageCase cases[] = {
        {"--scene sphere --medium hg --fat 3" + out, "--fat does not apply to --medium hg"},
        {"--scene sphere --albedo 0.5" + out, "--albedo does not apply to image renders"},
        {"--scene sphere --medium water --fat 3" + out, "--fat does not apply to --medium water"},
        {"--scene sphere --medium milk --sigma-s 2 --g 0.5" + out,
         "--sigma-s and --g do not apply to --medium milk"},
        {"--scene slab --json --spp 100 -o " + dir.file("slab.exr"),
         "-o does not apply to the slab mode"},
        {"--scene slab --json --medium milk --size 8x8", "--medium and --size do not apply"},
        {"--combine " + dir.file("a.exr") + " " + dir.file("b.exr") + " --spp 99" + out,
         "--spp does not apply to --combine"},
        {"--scene sphere --size 64x64x3" + out, "--size: must be WxH with two positive integers"},
        {"--scene sphere --size 64x" + out, "got '64x'"},
        {"--scene sphere --medium hg --size 8x8 --spp 1 -o " + dir.file("x.png"),
         "output cannot be PNG (use .exr or .hdr)"},
    };
    hdr::test::expect_usage_errors(HDR_RENDER_EXE, cases);
    EXPECT_EQ(dir.entry_count(), 0u);
}

// Issue #14: --noise-target stops tiles early (stderr says how far), --variance-output writes
// the per-pixel variance of the mean; both are refused outside image renders, and a
// noise-targeted render cannot be combined.
TEST(RenderCli, NoiseTargetAndVarianceOutput) {
    hdr::test::TempDir dir;
    const std::string common = "--scene sphere --medium hg --sigma-s 2 --sigma-a 0.1 --size 16x16 ";
    CliRun r = run(common + "--spp 256 --noise-target 0.1 --variance-output " +
                   dir.file("var.exr") + " -o " + dir.file("img.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("noise target 0.1: "), std::string::npos) << r.out;
    auto img = hdr::io::read_image(dir.file("img.exr"));
    auto var = hdr::io::read_image(dir.file("var.exr"));
    ASSERT_TRUE(img.ok() && var.ok());
    EXPECT_EQ(var->width(), 16);
    double v = 0;
    for (float x : var->data()) {
        EXPECT_GE(x, 0.0f);
        v += x;
    }
    EXPECT_GT(v, 0.0);
    CliRun c = run("--combine " + dir.file("img.exr") + " -o " + dir.file("sum.exr"));
    EXPECT_EQ(c.code, 2) << c.out;
    EXPECT_NE(c.out.find("noise target"), std::string::npos) << c.out;
    CliRun s = run("--scene slab --json --spp 100 --noise-target 0.1");
    EXPECT_EQ(s.code, 1);
    EXPECT_NE(s.out.find("--noise-target does not apply to the slab mode"), std::string::npos)
        << s.out;
    CliRun o =
        run(common + "--variance-output " + dir.file("img.exr") + " -o " + dir.file("img.exr"));
    EXPECT_EQ(o.code, 1) << o.out;
    CliRun bad = run(common + "--noise-target 2 -o " + dir.file("bad.exr"));
    EXPECT_EQ(bad.code, 1) << bad.out;
    EXPECT_NE(bad.out.find("noise target must lie in [0, 1)"), std::string::npos) << bad.out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("bad.exr")));
    EXPECT_FALSE(std::filesystem::exists(dir.file("sum.exr")));
}

// Issue #14: --delta-m is the δ-M approximation of Mie media (recorded in the scene label, so
// parts with and without it are not combined); refused where there is no peak to truncate.
TEST(RenderCli, DeltaMFlags) {
    hdr::test::TempDir dir;
    CliRun r =
        run("--scene box --medium water --size 8x8 --spp 2 --delta-m --delta-m-fraction "
            "0.2 -q -o " +
            dir.file("dm.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    auto im = hdr::io::read_image(dir.file("dm.exr"));
    ASSERT_TRUE(im.ok());
    auto prov = hdr::render::render_provenance(im->metadata());
    ASSERT_TRUE(prov.has_value());
    EXPECT_NE(prov->scene.find("delta_m=0.2"), std::string::npos) << prov->scene;

    const std::string out = " -o " + dir.file("x.exr");
    const hdr::test::UsageCase cases[] = {
        {"--scene sphere --medium hg --delta-m" + out, "--delta-m does not apply to --medium hg"},
        {"--scene sphere --medium milk --delta-m-fraction 0.2" + out,
         "--delta-m-fraction does not apply without --delta-m"},
        {"--scene slab --json --spp 100 --delta-m", "--delta-m does not apply to the slab mode"},
        {"--scene sphere --medium milk --phase hg --delta-m --size 8x8" + out, "tabulated"},
        {"--scene sphere --medium milk --delta-m --delta-m-fraction 1.5 --size 8x8" + out,
         "[0, 0.99]"},
    };
    hdr::test::expect_usage_errors(HDR_RENDER_EXE, cases);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

// Issue #20: --size 100000x100000 aborted on an uncaught std::bad_alloc (exit 134); the size is
// refused before any allocation, with the memory it would take.
// Issue #14: --bssrdf computes the medium's diffuse profile once, caches it in the
// --bssrdf-table file (the next run reads it), refuses another medium's table without
// touching it, and refuses the flags that cannot act with it.
TEST(RenderCli, BssrdfModeCachesItsProfile) {
    hdr::test::TempDir dir;
    const std::string table = dir.file("profile.txt");
    const std::string base =
        "--scene sphere --medium hg --sigma-s 20 --sigma-a 0.2 --g 0.7 --size 8x8 --spp 4 "
        "--bssrdf --bssrdf-paths 64 --bssrdf-table " +
        table;
    CliRun a = run(base + " -o " + dir.file("a.exr"));
    ASSERT_EQ(a.code, 0) << a.out;
    EXPECT_NE(a.out.find("diffuse profile: 64 walks"), std::string::npos) << a.out;
    ASSERT_TRUE(std::filesystem::exists(table));
    CliRun b = run(base + " -o " + dir.file("b.exr"));
    ASSERT_EQ(b.code, 0) << b.out;
    EXPECT_NE(b.out.find("diffuse profile read from"), std::string::npos) << b.out;
    auto ia = hdr::io::read_image(dir.file("a.exr"));
    auto ib = hdr::io::read_image(dir.file("b.exr"));
    ASSERT_TRUE(ia.ok() && ib.ok());
    for (int i = 0; i < 8 * 8 * 3; ++i) {
        ASSERT_EQ(ia->data()[i], ib->data()[i]);  // the cached table is the computed one
    }
    // Another medium: its table is not this one's, and the file is left as it was.
    const auto before = std::filesystem::file_size(table);
    CliRun c =
        run("--scene sphere --medium hg --sigma-s 10 --sigma-a 0.2 --g 0.7 --size 8x8 --spp 4 "
            "--bssrdf --bssrdf-paths 64 --bssrdf-table " +
            table + " -o " + dir.file("c.exr"));
    EXPECT_EQ(c.code, 2) << c.out;
    EXPECT_NE(c.out.find("another medium"), std::string::npos) << c.out;
    EXPECT_EQ(std::filesystem::file_size(table), before);
    EXPECT_FALSE(std::filesystem::exists(dir.file("c.exr")));
    const std::string out = " -o " + dir.file("x.exr");
    for (const std::string& args : {"--scene sphere --bssrdf-paths 64" + out,
                                    "--scene sphere --bssrdf --similarity" + out,
                                    "--scene sphere --bssrdf --no-refractive-nee" + out,
                                    std::string("--scene slab --json --bssrdf --spp 10")}) {
        CliRun r = run(args);
        EXPECT_EQ(r.code, 1) << args << "\n" << r.out;
        EXPECT_NE(r.out.find("does not apply"), std::string::npos) << args << "\n" << r.out;
    }
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

// Issue #14 (a real glass): --glass-wall renders the medium in a tumbler; its companions need
// it, and the BSSRDF mode, the sphere scene and the slab mode refuse it, writing nothing.
TEST(RenderCli, GlassWallFlags) {
    hdr::test::TempDir dir;
    const std::string hg = "--medium hg --sigma-s 2 --sigma-a 0.1 --size 8x8 --spp 2 ";
    CliRun ok =
        run("--scene milk-glass " + hg + "--glass-wall 2.5 --glass-base 5 --glass-ior 1.52" +
            " -o " + dir.file("a.exr"));
    ASSERT_EQ(ok.code, 0) << ok.out;
    EXPECT_TRUE(std::filesystem::exists(dir.file("a.exr")));
    const std::string out = " -o " + dir.file("x.exr");

    const struct {
        std::string args, message;
    } cases[] = {
        {"--scene milk-glass " + hg + "--glass-ior 1.6" + out, "without --glass-wall"},
        {"--scene milk-glass " + hg + "--glass-base 4" + out, "without --glass-wall"},
        {"--scene milk-glass " + hg + "--glass-wall 2 --bssrdf" + out,
         "not of a medium behind glass"},
        {"--scene sphere " + hg + "--glass-wall 2" + out, "the sphere scene has no glass"},
        {"--scene milk-glass " + hg + "--glass-wall -1" + out, "must be > 0"},
        {"--scene slab --json --glass-wall 2 --spp 10", "does not apply"},
    };

    for (const auto& c : cases) {
        CliRun r = run(c.args);
        EXPECT_EQ(r.code, 1) << c.args << "\n" << r.out;
        EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
    }
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

TEST(RenderCli, HugeImagesAreRefusedWithTheirSize) {
    hdr::test::TempDir dir;
    CliRun r = run("--scene sphere --medium hg --size 100000x100000 -o " + dir.file("x.exr"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("image size 100000x100000 is too large (120 GB of float RGB)"),
              std::string::npos)
        << r.out;
    // Within the per-side limit but beyond this machine's memory (51.5 GB of float RGB).
    const double phys = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGE_SIZE);
    if (phys < 50e9) {
        r = run("--scene sphere --medium hg --size 65536x65536 -o " + dir.file("x.exr"));
        EXPECT_EQ(r.code, 1) << r.out;
        EXPECT_NE(r.out.find("--size 65536x65536 needs about 51.5 GB of memory, more than this "
                             "machine's"),
                  std::string::npos)
            << r.out;
    }
    EXPECT_EQ(dir.entry_count(), 0u);
}

// Issue #20: --combine counted a part given twice twice, and combined parts of different
// scenes. Parts record their scene and sample ranges; the combination checks them.
TEST(RenderCli, CombineRefusesRepeatedAndForeignParts) {
    hdr::test::TempDir dir;
    const std::string common = "--scene sphere --medium hg --sigma-a 0.01 --size 12x8 -q ";
    const std::string sphere = common + "--sigma-s 0.2 --seed 3 ";
    ASSERT_EQ(run(sphere + "--spp 2 -o " + dir.file("p0.exr")).code, 0);
    ASSERT_EQ(run(sphere + "--spp 2 --first-sample 2 -o " + dir.file("p1.exr")).code, 0);
    ASSERT_EQ(run(sphere + "--spp 3 --first-sample 1 -o " + dir.file("over.exr")).code, 0);
    ASSERT_EQ(
        run(common + "--sigma-s 0.5 --seed 3 --spp 2 --first-sample 4 -o " + dir.file("denser.exr"))
            .code,
        0);
    ASSERT_EQ(run(common + "--sigma-s 0.2 --seed 4 --spp 2 -o " + dir.file("seed4.hdr")).code, 0);
    std::filesystem::copy_file(dir.file("p0.exr"), dir.file("copy.exr"));
    auto combine = [&](const std::string& parts) {
        return run("--combine " + parts + " -o " + dir.file("sum.exr"));
    };
    CliRun r = combine(dir.file("p0.exr") + " " + dir.file("p0.exr"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("p0.exr: given twice in --combine"), std::string::npos) << r.out;
    r = combine(dir.file("p0.exr") + " " + dir.file("copy.exr"));  // the same samples, renamed
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("hold the same samples 0..1 of seed 3"), std::string::npos) << r.out;
    r = combine(dir.file("p0.exr") + " " + dir.file("over.exr"));  // samples 1..3 overlap 0..1
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("the same samples 1..1 of seed 3"), std::string::npos) << r.out;
    r = combine(dir.file("p0.exr") + " " + dir.file("denser.exr"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("parts of different scenes"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("sigma_s=0.5"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("sum.exr")));
    // Disjoint ranges of one seed, and another seed (.hdr keeps the record too), combine; the
    // result records all three ranges, so combining it with p0 again is refused.
    r = combine(dir.file("p0.exr") + " " + dir.file("p1.exr") + " " + dir.file("seed4.hdr"));
    ASSERT_EQ(r.code, 0) << r.out;
    auto sum = hdr::io::read_image(dir.file("sum.exr"));
    ASSERT_TRUE(sum.ok());
    EXPECT_EQ(hdr::render::sample_count(sum->metadata()), 6);
    auto prov = hdr::render::render_provenance(sum->metadata());
    ASSERT_TRUE(prov.has_value());
    EXPECT_EQ(prov->samples,
              (std::vector<hdr::render::SampleRange>{{3, 0, 2}, {3, 2, 2}, {4, 0, 2}}));
    EXPECT_NE(prov->scene.find("scene=sphere medium=hg sigma_s=0.2"), std::string::npos)
        << prov->scene;
    r = run("--combine " + dir.file("sum.exr") + " " + dir.file("p0.exr") + " -o " +
            dir.file("again.exr"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("again.exr")));
}

TEST(RenderCli, InterruptLeavesNoOutput) {
    hdr::test::TempDir dir;
    hdr::test::TempDir logs;  // the tool's stderr, outside the directory that must stay empty
    std::string out = dir.file("never.exr");
    std::string log = logs.file("stderr.txt");
    std::string cmd = std::string(HDR_RENDER_EXE) +
                      " --scene milk-glass --medium hg --sigma-s 20 --sigma-a 0.001 --g 0.7"
                      " --size 256x256 --spp 100000 -o " +
                      out + " 2>" + log +
                      " & pid=$!;"
                      // SIGINT only once the render has started (its first progress line):
                      // during the set-up the signal ends the process at once (common/
                      // interrupt.h), which leaves nothing either but is not the path under
                      // test. A background job of a non-interactive shell may also start with
                      // SIGINT ignored, so resend until the tool stops.
                      " for i in $(seq 600); do grep -q rendering " +
                      log +
                      " && break; sleep 0.1; done;"
                      " for i in $(seq 60); do kill -INT $pid 2>/dev/null || break; sleep 1; done;"
                      " wait $pid; echo rc=$?; cat " +
                      log;
    const std::string text = hdr::test::run_tool("bash", "-c '" + cmd + "'").out;
    EXPECT_NE(text.find("rc=130"), std::string::npos) << text;
    EXPECT_NE(text.find("no output written"), std::string::npos) << text;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_EQ(dir.entry_count(), 0u);
}

TEST(ConvertCli, ProbeReprojection) {
    hdr::test::TempDir dir;
    hdr::Image ll(64, 32, 3, 0.5f);
    ASSERT_TRUE(hdr::io::write_image(dir.file("ll.exr"), ll).ok());
    std::string conv = HDR_CONVERT_EXE;
    ASSERT_EQ(std::system((conv + " " + dir.file("ll.exr") + " " + dir.file("an.exr") +
                           " --to-angular --probe-width 48")
                              .c_str()),
              0);
    auto an = hdr::io::read_image(dir.file("an.exr"));
    ASSERT_TRUE(an.ok());
    EXPECT_EQ(an->width(), 48);
    EXPECT_EQ(an->height(), 48);
    EXPECT_NEAR(an->at(24, 24, 1), 0.5f, 1e-3f);
    ASSERT_EQ(
        std::system((conv + " " + dir.file("an.exr") + " " + dir.file("back.exr") + " --to-latlong")
                        .c_str()),
        0);
    auto back = hdr::io::read_image(dir.file("back.exr"));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->width(), 96);
    EXPECT_EQ(back->height(), 48);
    hdr::Image odd(30, 20, 3, 1.0f);
    ASSERT_TRUE(hdr::io::write_image(dir.file("odd.exr"), odd).ok());
    int rc = std::system(
        (conv + " " + dir.file("odd.exr") + " " + dir.file("o.exr") + " --to-latlong 2>/dev/null")
            .c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2);
}

// hdr-convert between LDR and linear files (issue #20): LDR code values are sRGB, so a
// linear 0.2 is written as code 124 (not 51) and code 124 is read as 0.2016 (not 0.486).
TEST(ConvertCli, LdrFilesAreSrgbEncoded) {
    hdr::test::TempDir dir;
    hdr::Image lin(4, 2, 3, 0.2f);
    ASSERT_TRUE(hdr::io::write_image(dir.file("lin.exr"), lin).ok());
    const std::string conv = HDR_CONVERT_EXE;
    auto convert = [&](const std::string& args) {
        return WEXITSTATUS(std::system((conv + " " + args + " 2>/dev/null").c_str()));
    };
    ASSERT_EQ(convert(dir.file("lin.exr") + " " + dir.file("s.png")), 0);
    auto codes = hdr::io::read_ldr(dir.file("s.png"));
    ASSERT_TRUE(codes.ok());
    EXPECT_EQ(codes->at(1, 1, 0), 124);
    ASSERT_EQ(convert(dir.file("s.png") + " " + dir.file("back.exr")), 0);
    auto back = hdr::io::read_image(dir.file("back.exr"));
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(back->at(1, 1, 1), 0.2016f, 2e-4f);  // half floats: 11 bits
    // --ldr-transfer linear keeps code values as they are.
    ASSERT_EQ(convert(dir.file("lin.exr") + " " + dir.file("l.png") + " --ldr-transfer linear"), 0);
    auto lcodes = hdr::io::read_ldr(dir.file("l.png"));
    ASSERT_TRUE(lcodes.ok());
    EXPECT_EQ(lcodes->at(0, 0, 2), 51);
    EXPECT_EQ(convert(dir.file("lin.exr") + " " + dir.file("x.png") + " --ldr-transfer gamma"), 1);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

#endif

}  // namespace
