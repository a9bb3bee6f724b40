// SPDX-License-Identifier: MIT
// pipeline::merge_stack (hdr/pipeline/stack.h): files in, the same radiance map as
// merge::merge_frames on the same frames (and so as the in-memory calls it chains), with each
// response source, and the bad-input errors naming the file.

#include "hdr/pipeline/stack.h"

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
    // Duplicate exposure values name both files.
    std::vector<double> dup = t;
    dup[2] = dup[1];
    auto d = merge_stack(f->paths, dup);
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.error().to_string().find(f->paths[2]), std::string::npos) << d.error();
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

}  // namespace
}  // namespace hdr::pipeline
