// SPDX-License-Identifier: MIT
// pipeline::merge_stack (hdr/pipeline/stack.h): files in, the same radiance map as
// merge::merge_frames on the same frames (and so as the in-memory calls it chains), with each
// response source, and the bad-input errors naming the file.

#include "hdr/pipeline/stack.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/io/ldr.h"
#include "hdr/pipeline/response_csv.h"

#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::pipeline {
namespace {

using merge::ResponseSource;

struct Files {
    test::TempDir dir;
    test::SyntheticStack stack;
    std::vector<std::string> paths;
};

std::unique_ptr<Files> write_stack(int frames = 4) {
    auto f = std::make_unique<Files>();
    test::SyntheticStackParams p;
    p.frames = frames;
    f->stack = test::make_synthetic_stack(test::make_procedural_radiance(96, 64), p);
    for (size_t k = 0; k < f->stack.frames.size(); ++k) {
        f->paths.push_back(f->dir.file("f" + std::to_string(k) + ".png"));
        EXPECT_TRUE(io::write_ldr(f->paths.back(), f->stack.frames[k]).ok());
    }
    return f;
}

void expect_same(const Image& a, const Image& b) {
    ASSERT_EQ(a.width(), b.width());
    ASSERT_EQ(a.height(), b.height());
    ASSERT_EQ(a.data().size(), b.data().size());
    for (size_t i = 0; i < a.data().size(); ++i) {
        ASSERT_EQ(a.data()[i], b.data()[i]) << "sample " << i;
    }
}

void expect_same(const merge::StackMergeResult& a, const merge::StackMergeResult& b) {
    EXPECT_EQ(a.curve.g, b.curve.g);
    EXPECT_EQ(a.calibration.has_value(), b.calibration.has_value());
    EXPECT_EQ(a.refinement.has_value(), b.refinement.has_value());
    EXPECT_EQ(a.alignment.has_value(), b.alignment.has_value());
    expect_same(a.merged.radiance, b.merged.radiance);
    expect_same(a.merged.confidence, b.merged.confidence);
}

TEST(MergeStack, RecoveredResponseMatchesMergeFramesAndTheInMemoryCalls) {
    auto f = write_stack();
    std::vector<std::string> stages;
    StackParams sp;
    auto r = merge_stack(f->paths, f->stack.exposure_values, sp, [&](std::string_view s, double) {
        if (stages.empty() || stages.back() != s) {
            stages.emplace_back(s);
        }
    });
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_TRUE(r->calibration.has_value());
    ASSERT_TRUE(r->refinement.has_value());
    EXPECT_FALSE(r->alignment.has_value());
    EXPECT_EQ(stages, (std::vector<std::string>{"calibrating", "refining", "merging"}));
    // The same as merge_frames on the frames the files hold.
    auto in_memory = merge::merge_frames(f->stack.frames, f->stack.exposure_values, sp);
    ASSERT_TRUE(in_memory.ok()) << in_memory.error();
    expect_same(*r, *in_memory);
    EXPECT_EQ(r->refinement->rms_after, in_memory->refinement->rms_after);
    // Recovery, refinement (refine.h), merge: the same curve and map as the in-memory calls.
    auto rec = response::recover_response_debevec(f->stack.frames, f->stack.exposure_values);
    ASSERT_TRUE(rec.ok());
    auto refined = merge::refine_response(f->stack.frames, f->stack.exposure_values, rec->curve);
    ASSERT_TRUE(refined.ok()) << refined.error();
    EXPECT_EQ(r->curve.g, refined->curve.g);
    EXPECT_EQ(r->refinement->rms_after, refined->report.rms_after);
    auto m = merge::merge_exposures(f->stack.frames, f->stack.exposure_values, refined->curve);
    ASSERT_TRUE(m.ok());
    expect_same(r->merged.radiance, m->radiance);

    // Without refinement: the recovered curve as solved.
    sp.refine = false;
    auto plain = merge_stack(f->paths, f->stack.exposure_values, sp);
    ASSERT_TRUE(plain.ok()) << plain.error();
    EXPECT_FALSE(plain->refinement.has_value());
    EXPECT_EQ(plain->curve.g, rec->curve.g);
}

TEST(MergeStack, LinearAndFileResponsesAndAlignment) {
    auto f = write_stack();
    StackParams sp;
    sp.response = ResponseSource::kLinear;
    sp.align = true;
    sp.merge.confidence = true;
    auto lin = merge_stack(f->paths, f->stack.exposure_values, sp);
    ASSERT_TRUE(lin.ok()) << lin.error();
    EXPECT_FALSE(lin->calibration.has_value());
    ASSERT_TRUE(lin->alignment.has_value());
    for (const merge::FrameAlignment& a : lin->alignment->frames) {
        EXPECT_EQ(a.shift, (merge::Shift{0, 0}));  // synthetic frames are registered
    }
    EXPECT_EQ(lin->merged.confidence.width(), 96);
    auto lin_frames = merge::merge_frames(f->stack.frames, f->stack.exposure_values, sp);
    ASSERT_TRUE(lin_frames.ok()) << lin_frames.error();
    expect_same(*lin, *lin_frames);
    auto m = merge::merge_exposures(
        f->stack.frames, f->stack.exposure_values, response::ResponseCurve::linear(256), sp.merge);
    ASSERT_TRUE(m.ok());
    expect_same(lin->merged.radiance, m->radiance);

    // A response file: read by the pipeline and passed to merge_frames as the given curve.
    const std::string csv = f->dir.file("truth.csv");
    ASSERT_TRUE(write_response_csv(csv, f->stack.truth).ok());
    StackParams fp;
    fp.response = ResponseSource::kGiven;
    fp.response_file = csv;
    auto from_file = merge_stack(f->paths, f->stack.exposure_values, fp);
    ASSERT_TRUE(from_file.ok()) << from_file.error();
    auto csv_back = read_response_csv(csv);
    ASSERT_TRUE(csv_back.ok());
    merge::StackMergeParams gp;
    gp.response = ResponseSource::kGiven;
    gp.response_curve = *csv_back;
    auto given = merge::merge_frames(f->stack.frames, f->stack.exposure_values, gp);
    ASSERT_TRUE(given.ok()) << given.error();
    expect_same(*from_file, *given);
    auto ideal = merge::merge_exposures(f->stack.frames, f->stack.exposure_values, *csv_back);
    ASSERT_TRUE(ideal.ok());
    expect_same(from_file->merged.radiance, ideal->radiance);
}

TEST(MergeStack, BadInputNamesTheFile) {
    auto f = write_stack(3);
    const std::vector<double>& t = f->stack.exposure_values;
    // One image.
    auto one = merge_stack(std::span(f->paths).first(1), std::span(t).first(1));
    ASSERT_FALSE(one.ok());
    EXPECT_EQ(one.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(one.error().message.find(f->paths[0]), std::string::npos) << one.error();
    // Counts differ.
    auto counts = merge_stack(f->paths, std::span(t).first(2));
    ASSERT_FALSE(counts.ok());
    EXPECT_EQ(counts.error().code, ErrorCode::kInvalidArgument);
    // Frames sharing an exposure value are accepted (MergeStack.FramesThatShareAnExposure...);
    // all equal is an error naming a file.
    const std::vector<double> same(3, t[1]);
    auto d = merge_stack(f->paths, same);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(d.error().to_string().find(f->paths[0] + ": all 3 frames have the same exposure"),
              std::string::npos)
        << d.error();
    // The same file twice (with two times) is a slip, not two exposures.
    std::vector<std::string> twice = f->paths;
    twice[2] = f->dir.file("./f0.png");
    auto tw = merge_stack(twice, t);
    ASSERT_FALSE(tw.ok());
    EXPECT_EQ(tw.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(tw.error().message.find("given twice (frames 1 and 3)"), std::string::npos)
        << tw.error();
    // An unreadable frame.
    std::vector<std::string> missing = f->paths;
    missing[1] = f->dir.file("nope.png");
    auto u = merge_stack(missing, t);
    ASSERT_FALSE(u.ok());
    EXPECT_NE(u.error().to_string().find("nope.png"), std::string::npos) << u.error();
    // A response file with the wrong number of rows.
    const std::string csv = f->dir.file("short.csv");
    {
        std::ofstream out(csv);
        out << "z,r,g,b\n0,-1,-1,-1\n1,0,0,0\n2,1,1,1\n";
    }
    StackParams fp;
    fp.response = ResponseSource::kGiven;
    fp.response_file = csv;
    auto bad = merge_stack(f->paths, t, fp);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().to_string().find("short.csv"), std::string::npos) << bad.error();
    // A well-formed response file whose levels do not fit 8-bit frames.
    const std::string wide = f->dir.file("wide.csv");
    ASSERT_TRUE(write_response_csv(wide, response::ResponseCurve::linear(1024)).ok());
    fp.response_file = wide;
    auto misfit = merge_stack(f->paths, t, fp);
    ASSERT_FALSE(misfit.ok());
    EXPECT_EQ(misfit.error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(misfit.error().message.rfind(wide + ": ", 0), 0u) << misfit.error();
    // A response file with another source is an error, not ignored.
    fp.response = ResponseSource::kRecover;
    auto ignored = merge_stack(f->paths, t, fp);
    ASSERT_FALSE(ignored.ok());
    EXPECT_EQ(ignored.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(ignored.error().message.find("kGiven"), std::string::npos) << ignored.error();
}

/// RMS of ln(merged / true) over the samples the bracket holds (test::exposed_samples), after
/// removing the free scale (the mean log ratio).
double log_rms(const Image& merged, const Image& truth, const std::vector<uint8_t>& mask) {
    double sum = 0.0, sum2 = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < mask.size(); ++i) {
        const float m = merged.data()[i];
        if (mask[i] != 0 && m > 0.0f) {
            const double d = std::log(m / truth.data()[i]);
            sum += d;
            sum2 += d * d;
            ++n;
        }
    }
    const double mean = sum / static_cast<double>(n);
    return std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
}

TEST(MergeStack, FramesThatShareAnExposureAreAveraged) {
    // Issue #17/#20: two frames with the same t·ISO/N² (the Nikon D90's 4 s @ ISO 2500 and 2 s @
    // ISO 5000) were refused. They are two noisy measurements of the same exposure: the Debevec
    // solve takes both, and the merge averages them, so the map gets less noisy, not worse.
    const Image radiance = test::make_procedural_radiance(128, 96);
    test::SyntheticStackParams three;
    three.stop_offsets = {-2.0, 0.0, 2.0};
    three.full_well = 500.0;  // noisy, so that averaging shows
    test::SyntheticStackParams four = three;
    four.stop_offsets = {-2.0, 0.0, 0.0, 2.0};  // frame 3 repeats frame 2's exposure
    const test::SyntheticStack s3 = test::make_synthetic_stack(radiance, three);
    const test::SyntheticStack s4 = test::make_synthetic_stack(radiance, four);
    ASSERT_EQ(s4.exposure_values[1], s4.exposure_values[2]);
    // The files of the four-frame stack through the whole pipeline (response recovered).
    test::TempDir dir;
    std::vector<std::string> paths;
    for (size_t k = 0; k < s4.frames.size(); ++k) {
        paths.push_back(dir.file("f" + std::to_string(k) + ".png"));
        ASSERT_TRUE(io::write_ldr(paths.back(), s4.frames[k]).ok());
    }
    auto merged = merge_stack(paths, s4.exposure_values);
    ASSERT_TRUE(merged.ok()) << merged.error();
    ASSERT_TRUE(merged->calibration.has_value());
    EXPECT_TRUE(merged->calibration->converged) << merged->calibration->to_string();
    const std::vector<uint8_t> mask = test::exposed_samples(radiance, s4);
    const double recovered = log_rms(merged->merged.radiance, radiance, mask);
    // The same recovery without the repeated frame.
    auto merged3 = merge::merge_frames(s3.frames, s3.exposure_values);
    ASSERT_TRUE(merged3.ok()) << merged3.error();
    const double recovered3 =
        log_rms(merged3->merged.radiance, radiance, test::exposed_samples(radiance, s3));
    // Through the true response, with and without the repeated frame: the repeat lowers the
    // noise (frames 2 and 3 have independent noise, Rng(seed, j)).
    auto with = merge::merge_exposures(s4.frames, s4.exposure_values, s4.truth);
    auto without = merge::merge_exposures(s3.frames, s3.exposure_values, s3.truth);
    ASSERT_TRUE(with.ok() && without.ok());
    const double e4 = log_rms(with->radiance, radiance, mask);
    const double e3 = log_rms(without->radiance, radiance, test::exposed_samples(radiance, s3));
    std::printf(
        "log-radiance RMS, true response: 3 frames %.4f, 4 (one repeated) %.4f; recovered: "
        "%.4f, %.4f\n",
        e3,
        e4,
        recovered3,
        recovered);
    EXPECT_LT(e4, 0.95 * e3);
    EXPECT_LT(recovered, recovered3);
}

TEST(StackFrames, EverySourceGoesThroughOneRuleAndPrintsOneTable) {
    // A stack file with F_NUMBER and ISO columns: t·ISO/N² relative to the first frame.
    test::TempDir dir;
    for (const char* n : {"a.jpg", "b.jpg", "c.jpg"}) {
        std::ofstream(dir.file(n)) << "";
    }
    std::ofstream(dir.file("s.txt")) << "# file seconds f-number iso\n"
                                        "a.jpg 1/4 8 100\n"
                                        "b.jpg 1/8 8 200\n"  // same exposure as a.jpg
                                        "c.jpg 1 4 100\n";   // 4 · (8/4)^2 = 16
    auto f = frames_from_stack_file(dir.file("s.txt"));
    ASSERT_TRUE(f.ok()) << f.error();
    EXPECT_EQ(f->exposures, (std::vector<double>{0.25, 0.25, 4.0}));
    ASSERT_EQ(f->notes.size(), 1u);
    EXPECT_EQ(f->notes[0], "frames 1 and 2 share an exposure value (0.25): they are averaged");
    const std::string table = f->table();
    EXPECT_NE(table.find("frame  file   time       f/N     ISO    exposure   stops\n"),
              std::string::npos)
        << table;
    EXPECT_NE(table.find("3      c.jpg  1 s        4       100    4          +4.00\n"),
              std::string::npos)
        << table;
    EXPECT_NE(table.find("2      b.jpg  1/8 s      8       200    0.25       +0.00\n"),
              std::string::npos)
        << table;
    // Times typed on a command line: nothing known of aperture or ISO, and nothing noted.
    const std::vector<std::string> images = {"x.jpg", "y.jpg"};
    auto t = frames_from_times(images, std::vector<double>{0.5, 1.0 / 60});
    ASSERT_TRUE(t.ok()) << t.error();
    EXPECT_TRUE(t->notes.empty());
    EXPECT_NE(t->table().find("2      y.jpg  1/60 s     -       -      0.016667   -4.91"),
              std::string::npos)
        << t->table();
    auto miscount = frames_from_times(images, std::vector<double>{1});
    ASSERT_FALSE(miscount.ok());
    EXPECT_EQ(miscount.error().message, "1 times for 2 images");
    // EXIF: the Nikon D90 frames, whose first two share an exposure.
    std::vector<std::string> nikon;
    for (const char* n : {"0011.JPG", "0012.JPG", "0013.JPG"}) {
        nikon.push_back(test::shared_data(std::string("stacks/nikon_d90_night/") + n));
    }
    auto e = frames_from_exif(nikon);
    ASSERT_TRUE(e.ok()) << e.error();
    EXPECT_EQ(e->exposures[0], e->exposures[1]);
    EXPECT_NEAR(e->exposures[2], 2.56, 1e-12);
    EXPECT_NE(e->table().find("0012.JPG  2 s        16      5000   4          +0.00"),
              std::string::npos)
        << e->table();
    // A missing image of a stack file is named with its line.
    std::ofstream(dir.file("gone.txt")) << "a.jpg 1\nmissing.jpg 2\n";
    auto gone = frames_from_stack_file(dir.file("gone.txt"));
    ASSERT_FALSE(gone.ok());
    EXPECT_EQ(gone.error().message.rfind(dir.file("gone.txt") + ":2: missing.jpg: no such file", 0),
              0u)
        << gone.error();
}

}  // namespace
}  // namespace hdr::pipeline
