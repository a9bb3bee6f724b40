// SPDX-License-Identifier: MIT
// tonemap_ward_rows (ward_rows.h) against tonemap_ward: the same report and the same output
// values, bit for bit, for every part of the human model, grey and RGBA input, bad pixels, and
// any band size; errors stop it before the sink sees anything.
#include "hdr/tonemap/ward_rows.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"
#include "hdr/tonemap/ward_histogram.h"

namespace hdr::tonemap {
namespace {

// A dim room with a window and a lamp (radiance, W/sr/m²), `nc` channels, seeded; `dim`
// scales it (1e-4 makes a night scene on which colour and acuity loss act).
Image scene(int w, int h, int nc, double dim, uint64_t seed) {
    Image im(w, h, nc);
    Rng rng(seed);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const double base = 0.02 * (1.0 + 0.8 * std::sin(0.05 * x) * std::cos(0.07 * y));
            const bool window = x > w / 2 && x < 3 * w / 4 && y > h / 5 && y < h / 2;
            const double dx = x - w / 5.0;
            const double dy = y - h / 3.0;
            const bool lamp = dx * dx + dy * dy < 9.0;
            const double l = (lamp ? 2000.0 : window ? 30.0 : base) * dim;
            float* p = im.pixel(x, y);
            for (int c = 0; c < nc; ++c) {
                const double tint = c == 0 ? 1.1 : c == 1 ? 1.0 : 0.7;
                p[c] = c == 3 ? 1.0f
                              : static_cast<float>(l * (nc >= 3 ? tint : 1.0) *
                                                   (0.9 + 0.2 * rng.uniform_double()));
            }
        }
    }
    return im;
}

struct Streamed {
    WardReport report;
    Image image;
    int begins = 0;
    std::vector<int> passes;    // rows read per pass
    int most_rows_read = 0;     // by one read call
    int most_rows_written = 0;  // by one write call
};

// Runs tonemap_ward_rows over `im` as a RowSource, collecting the sink's rows.
Result<Streamed> stream(const Image& im,
                        const WardParams& params,
                        const WardRowsOptions& opt,
                        int fail_at_row = -1) {
    Streamed s;
    RowSource src;
    src.width = im.width();
    src.height = im.height();
    src.channels = im.channels();
    src.metadata = im.metadata();
    int expect = 0;
    src.read = [&](int y, std::span<float> rows) -> Result<void> {
        if (y == 0) {
            s.passes.push_back(0);
            expect = 0;
        }
        EXPECT_EQ(y, expect) << "rows out of order";
        const size_t rv = static_cast<size_t>(im.width()) * im.channels();
        const int n = static_cast<int>(rows.size() / rv);
        if (fail_at_row >= y && fail_at_row < y + n) {
            return make_error(ErrorCode::kCorruptData, "x.hdr", "scanline 5: bad RLE run");
        }
        std::memcpy(rows.data(), im.row(y), rows.size() * sizeof(float));
        expect = y + n;
        s.passes.back() += n;
        s.most_rows_read = std::max(s.most_rows_read, n);
        return {};
    };
    const int oc = im.channels() == 1 ? 1 : 3;
    s.image = Image(im.width(), im.height(), oc);
    int next = 0;
    RowSink sink;
    sink.begin = [&](const Metadata& encoding) -> Result<void> {
        ++s.begins;
        EXPECT_EQ(next, 0);
        s.image.metadata() = encoding;
        return {};
    };
    sink.write = [&](int y, std::span<const float> rows) -> Result<void> {
        EXPECT_EQ(y, next) << "bands out of order";
        EXPECT_EQ(s.begins, 1);
        std::memcpy(s.image.row(y), rows.data(), rows.size() * sizeof(float));
        const int n = static_cast<int>(rows.size() / (static_cast<size_t>(im.width()) * oc));
        next = y + n;
        s.most_rows_written = std::max(s.most_rows_written, n);
        return {};
    };
    HDR_ASSIGN_OR_RETURN(s.report, tonemap_ward_rows(src, sink, params, opt));
    EXPECT_EQ(next, im.height()) << "not every row written";
    return s;
}

// Bit-for-bit equality of the two paths' results.
void expect_same(const WardResult& m, const Streamed& s) {
    const WardReport& a = m.report;
    const WardReport& b = s.report;
    EXPECT_EQ(a.histogram.counts, b.histogram.counts);
    EXPECT_EQ(a.histogram.log_min, b.histogram.log_min);
    EXPECT_EQ(a.histogram.log_max, b.histogram.log_max);
    EXPECT_EQ(a.adjusted, b.adjusted);
    EXPECT_EQ(a.curve.cdf, b.curve.cdf);
    EXPECT_EQ(a.curve.linear, b.curve.linear);
    EXPECT_EQ(a.curve.linear_scale, b.curve.linear_scale);
    EXPECT_EQ(a.log_average, b.log_average);
    EXPECT_EQ(a.point_samples, b.point_samples);
    EXPECT_EQ(a.clipped_pixels, b.clipped_pixels);
    EXPECT_EQ(a.notes, b.notes);
    EXPECT_EQ(a.faults.negative_pixels, b.faults.negative_pixels);
    EXPECT_EQ(a.faults.nonfinite_pixels, b.faults.nonfinite_pixels);
    EXPECT_EQ(a.faults.clamped_pixels, b.faults.clamped_pixels);
    EXPECT_EQ(a.faults.clamped_to, b.faults.clamped_to);
    EXPECT_EQ(a.applied.contrast, b.applied.contrast);
    EXPECT_EQ(a.applied.glare, b.applied.glare);
    EXPECT_EQ(a.applied.color_loss, b.applied.color_loss);
    EXPECT_EQ(a.applied.acuity, b.applied.acuity);
    ASSERT_EQ(m.image.width(), s.image.width());
    ASSERT_EQ(m.image.channels(), s.image.channels());
    const std::span<const float> x = m.image.data();
    const std::span<const float> y = s.image.data();
    size_t differ = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        differ += std::memcmp(&x[i], &y[i], sizeof(float)) != 0;
    }
    EXPECT_EQ(differ, 0u) << "of " << x.size() << " values";
    EXPECT_EQ(m.image.metadata().find(kMetaCicp) != nullptr,
              s.image.metadata().find(kMetaCicp) != nullptr);
}

void check(const Image& im, const WardParams& params, const WardRowsOptions& opt) {
    auto m = tonemap_ward(im, params);
    ASSERT_TRUE(m.ok()) << m.error().message;
    auto s = stream(im, params, opt);
    ASSERT_TRUE(s.ok()) << s.error().message;
    expect_same(*m, *s);
}

TEST(WardRows, PlainWardIsBitIdenticalToTheInMemoryPath) {
    const Image im = scene(301, 203, 3, 1.0, 1);
    for (int band : {1, 7, 16, 64, 500}) {
        SCOPED_TRACE("band_rows " + std::to_string(band));
        check(im, WardParams{}, {band, 3});
    }
}

TEST(WardRows, HumanModelOnANightSceneIsBitIdentical) {
    // Every part of the model acts here (checked), acuity with a pyramid of several levels.
    const Image im = scene(333, 250, 3, 1e-4, 2);
    WardParams p;
    p.human = HumanVisibility::all();
    auto m = tonemap_ward(im, p);
    ASSERT_TRUE(m.ok());
    EXPECT_TRUE(m->report.applied.glare);
    EXPECT_TRUE(m->report.applied.color_loss);
    EXPECT_TRUE(m->report.applied.acuity);
    EXPECT_TRUE(m->report.applied.contrast);
    for (int band : {1, 5, 16, 33}) {
        for (int inflight : {1, 4}) {
            SCOPED_TRACE("band_rows " + std::to_string(band) + " in flight " +
                         std::to_string(inflight));
            auto s = stream(im, p, {band, inflight});
            ASSERT_TRUE(s.ok()) << s.error().message;
            expect_same(*m, *s);
            // Pass 1, level 2 of the pyramid, the mapping: three reads of the picture, never
            // more than a band and its margins (4 rows either side) at a time, written a band
            // at a time: the memory is bounded by bands, not by the picture.
            EXPECT_EQ(s->passes, (std::vector<int>{250, 250, 250}));
            EXPECT_LE(s->most_rows_read, std::max(band, 4 * std::max(1, band / 4)) + 8);
            EXPECT_LE(s->most_rows_written, band);
        }
    }
}

TEST(WardRows, PcondCompatDisplaysAndGamutAreBitIdentical) {
    const Image night = scene(240, 161, 3, 3e-4, 3);
    WardParams p;
    p.human = HumanVisibility::all();
    p.compat = WardCompat::pcond();
    p.gamut = GamutMapping::kDesaturate;
    check(night, p, {});
    WardParams pq;
    pq.display.transfer = TransferFunction::kPq;
    pq.display.primaries = DisplayPrimaries::kRec2020;
    pq.ld_max = 1000.0;
    pq.ld_min = 0.05;
    pq.human.glare = true;
    check(scene(240, 161, 3, 1.0, 4), pq, {9, 2});
    // A scene whose range fits the display: the linear fallback.
    Image flat(64, 48, 3);
    for (float& v : flat.data()) {
        v = 0.3f;
    }
    check(flat, WardParams{}, {});
}

TEST(WardRows, GreyAndRgbaInputAreBitIdentical) {
    WardParams p;
    p.human = HumanVisibility::all();
    check(scene(200, 150, 1, 1e-4, 5), p, {16, 4});
    check(scene(200, 150, 4, 1e-4, 6), p, {16, 4});
}

TEST(WardRows, BadPixelsAreSanitisedAsInMemory) {
    // NaN, -inf, negative and +inf pixels: +inf is clamped to the largest finite value, which
    // the streamed path learns in extra passes.
    Image im = scene(180, 120, 3, 1e-4, 7);
    im.pixel(3, 4)[0] = std::numeric_limits<float>::quiet_NaN();
    im.pixel(100, 50)[1] = -std::numeric_limits<float>::infinity();
    im.pixel(10, 110)[2] = -0.5f;
    im.pixel(36, 40)[0] = std::numeric_limits<float>::infinity();
    WardParams p;
    p.human = HumanVisibility::all();
    auto m = tonemap_ward(im, p);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->report.faults.nonfinite_pixels, 2u);  // NaN, -inf
    EXPECT_EQ(m->report.faults.negative_pixels, 1u);
    EXPECT_EQ(m->report.faults.clamped_pixels, 1u);
    EXPECT_TRUE(m->report.applied.acuity);
    auto s = stream(im, p, {16, 4});
    ASSERT_TRUE(s.ok()) << s.error().message;
    expect_same(*m, *s);
    EXPECT_GT(s->report.faults.clamped_to, 0.0);
    // Stats, largest value, stats again with +inf clamped, (the pyramid's level 2 when the
    // blur reaches 4 pixels), the mapping.
    EXPECT_GE(s->passes.size(), 4u);
    for (int rows : s->passes) {
        EXPECT_EQ(rows, 120);
    }
}

TEST(WardRows, AReadErrorStopsItBeforeTheSinkBegins) {
    const Image im = scene(100, 80, 3, 1.0, 8);
    auto s = stream(im, WardParams{}, {16, 4}, /*fail_at_row=*/40);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kCorruptData);
    EXPECT_NE(s.error().message.find("scanline 5"), std::string::npos) << s.error().message;
}

TEST(WardRows, BadArgumentsAreErrors) {
    RowSource src;
    RowSink sink;
    auto r = tonemap_ward_rows(src, sink, WardParams{});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    src.width = src.height = 8;
    src.read = [](int, std::span<float>) { return Result<void>{}; };
    sink.begin = [](const Metadata&) { return Result<void>{}; };
    sink.write = [](int, std::span<const float>) { return Result<void>{}; };
    auto o = tonemap_ward_rows(src, sink, WardParams{}, {0, 4});
    ASSERT_FALSE(o.ok());
    EXPECT_EQ(o.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace hdr::tonemap
