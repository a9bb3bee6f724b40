// SPDX-License-Identifier: MIT
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"
#include "hdr/tonemap/ward_histogram.h"

#include "tonemap/ward_impl.h"
#include "veil_oracles.h"

namespace hdr::tonemap {
namespace {

constexpr double kEfficacy = 179.0;

// An RGB image whose pixel (x, y) has luminance lum(x, y) cd/m² and chromaticity rgb(x, y)
// (scaled so that Rec.709 luminance matches).
Image scene(int w,
            int h,
            const std::function<double(int, int)>& lum,
            const std::function<std::array<float, 3>(int, int)>& colour = nullptr) {
    Image im(w, h, 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            std::array<float, 3> c = colour ? colour(x, y) : std::array<float, 3>{1, 1, 1};
            const double yc = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            const double k = lum(x, y) / kEfficacy / yc;
            for (int i = 0; i < 3; ++i) {
                im.at(x, y, i) = static_cast<float>(k * c[i]);
            }
        }
    }
    return im;
}

// A log ramp from lo to hi cd/m² along x.
Image log_ramp(int w, int h, double lo, double hi) {
    return scene(w, h, [=](int x, int) { return lo * std::pow(hi / lo, x / (w - 1.0)); });
}

// Overwrites rows [y0, y1) with a log ramp from lo to hi cd/m² along x (grey), so that the
// region a test looks at is not the darkest part of the scene (the darkest luminance maps to
// display black by design).
void add_ramp_rows(Image* im, int y0, int y1, double lo, double hi) {
    const int w = im->width();
    for (int y = y0; y < y1; ++y) {
        for (int x = 0; x < w; ++x) {
            const float v = static_cast<float>(lo * std::pow(hi / lo, x / (w - 1.0)) / kEfficacy);
            for (int c = 0; c < 3; ++c) {
                im->at(x, y, c) = v;
            }
        }
    }
}

WardParams linear_display(double fov = 40.0) {
    WardParams p;
    p.display.transfer = TransferFunction::kLinear;
    p.fov_degrees = fov;
    return p;
}

double out_luma(const Image& im, int x, int y) {
    const float* p = im.pixel(x, y);
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

// Display luminance of an output pixel under the display model of ward_histogram.h.
double display_lum(const Image& im, const WardParams& p, int x, int y) {
    return p.ld_min + (p.ld_max - p.ld_min) * out_luma(im, x, y);
}

TEST(WardTvi, MatchesFerwerdaBranches) {
    // Eq. 10, each branch at one point, computed by hand from its formula.
    EXPECT_NEAR(threshold_vs_intensity(1e-5), 1.38e-3, 1e-9);
    EXPECT_NEAR(threshold_vs_intensity(1e-2),
                std::pow(10.0, std::pow(0.405 * -2 + 1.6, 2.18) - 2.86),
                1e-12);
    EXPECT_NEAR(threshold_vs_intensity(0.5), 0.5 * std::pow(10.0, -0.395), 1e-12);
    EXPECT_NEAR(threshold_vs_intensity(1.0), std::pow(10.0, std::pow(0.65, 2.7) - 0.72), 1e-12);
    EXPECT_NEAR(threshold_vs_intensity(1000.0), 1000.0 * std::pow(10.0, -1.255), 1e-9);
    // Continuous (within 3%) at the branch points, and increasing.
    for (double l10 : {-3.94, -1.44, -0.0184, 1.9}) {
        const double a = threshold_vs_intensity(std::pow(10.0, l10 - 1e-9));
        const double b = threshold_vs_intensity(std::pow(10.0, l10 + 1e-9));
        EXPECT_NEAR(a / b, 1.0, 0.03) << l10;  // the fit jumps 2.8% at -1.44
    }
    for (double l = 1e-4; l < 1e5; l *= 1.5) {
        EXPECT_LT(threshold_vs_intensity(l), threshold_vs_intensity(l * 1.5));
    }
}

TEST(WardAcuity, ShalerDataPointsAndClamping) {
    EXPECT_NEAR(visual_acuity(std::pow(10.0, -3.10503)), 2.09, 1e-9);
    EXPECT_NEAR(visual_acuity(std::pow(10.0, 0.29397)), 37.42, 1e-9);
    EXPECT_NEAR(visual_acuity(1e-8), 2.09, 1e-12);  // constant below the data
    EXPECT_NEAR(visual_acuity(1e8), 51.09, 1e-12);  // and above
    EXPECT_NEAR(visual_acuity(0.0), 2.09, 1e-12);
}

TEST(WardView, FovealGridFromViewMetadataAndDefaults) {
    const std::string v = "-vtv -vp 0 0 0 -vd 0 1 0 -vh 45 -vv 30";
    auto g = detail::view_geometry(1000, 600, &v, std::nullopt);
    ASSERT_TRUE(g.ok());
    // pcond: 2 tan(a/2) / 1° samples: 47.46 -> 47, 30.71 -> 31.
    EXPECT_EQ(g->fvx, 47);
    EXPECT_EQ(g->fvy, 31);
    EXPECT_EQ(g->source, "VIEW metadata");
    auto d = detail::view_geometry(400, 200, nullptr, std::nullopt);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->fvx, 42);  // 40° across the longer side
    EXPECT_NEAR(d->fov_h, 40.0, 1e-12);
    EXPECT_EQ(d->source, "default");
    const std::string fish = "-vta -vh 180 -vv 180";
    auto f = detail::view_geometry(1000, 1000, &fish, std::nullopt);
    ASSERT_TRUE(f.ok());
    EXPECT_FALSE(f->perspective);
    EXPECT_EQ(f->fvx, 180);
    auto p = detail::view_geometry(1000, 1000, &fish, 60.0);  // the parameter wins
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->fvx, 66);  // 2 tan 30° / 1° = 66.2
}

// The other view types, with the image-plane extents of Radiance's setview (image.c) that
// pcond.c getfovimg divides by the 1° foveal diameter.
TEST(WardView, FovealGridOfFisheyeAndPanoramaViews) {
    const std::string hem = "-vth -vh 180 -vv 180";
    auto h = detail::view_geometry(1000, 1000, &hem, std::nullopt);
    ASSERT_TRUE(h.ok());
    EXPECT_EQ(h->fvx, 115);  // hemispherical: 2 sin 90° / 1° = 114.6
    EXPECT_EQ(h->fvy, 115);
    const std::string cyl = "-vtc -vh 360 -vv 60";
    auto c = detail::view_geometry(3000, 500, &cyl, std::nullopt);
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->fvx, 360);  // cylindrical: the angle across,
    EXPECT_EQ(c->fvy, 66);   // a tangent plane down: 2 tan 30° / 1° = 66.2
    auto wide = detail::view_geometry(2000, 1000, nullptr, 360.0);  // a parameter >= 180°
    ASSERT_TRUE(wide.ok());
    EXPECT_EQ(wide->fvx, 360);  // equal-angle
    EXPECT_EQ(wide->fvy, 180);
}

TEST(WardView, BadViewStringIsAnError) {
    const std::string bad = "-vtv -vh wide";
    auto g = detail::view_geometry(10, 10, &bad, std::nullopt);
    ASSERT_FALSE(g.ok());
    EXPECT_EQ(g.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(g.error().message.find("-vh"), std::string::npos);
}

TEST(WardGlare, FftVeilMatchesDirectSum) {
    cv::Mat fov(17, 23, CV_32FC3);
    Rng rng(7);
    for (int y = 0; y < fov.rows; ++y) {
        for (int x = 0; x < fov.cols; ++x) {
            for (int c = 0; c < 3; ++c) {
                fov.at<cv::Vec3f>(y, x)[c] = std::exp(8.0f * rng.uniform_float());
            }
        }
    }
    fov.at<cv::Vec3f>(3, 4) = cv::Vec3f(1e5f, 1e5f, 1e5f);  // a source
    cv::Mat fast = detail::compute_veil(fov);
    cv::Mat slow = test::compute_veil_direct(fov);
    double worst = 0.0;
    for (int y = 0; y < fov.rows; ++y) {
        for (int x = 0; x < fov.cols; ++x) {
            for (int c = 0; c < 3; ++c) {
                const double a = fast.at<cv::Vec3f>(y, x)[c];
                const double b = slow.at<cv::Vec3f>(y, x)[c];
                worst = std::max(worst, std::abs(a - b) / b);
            }
        }
    }
    EXPECT_LT(worst, 1e-4);
}

// Our FFT veil (grid distance as the angle) against pcond's own veil (pcond4.c compveil: true
// angles between view directions, weight 0.5 / (1 - cos θ)) on the foveal grids of 40° and
// 60° perspective views, with a sun-like source off the axis over a dim room.
TEST(WardGlare, FftVeilAgreesWithPcondVeil) {
    for (double fov : {40.0, 60.0}) {
        auto g = detail::view_geometry(480, 320, nullptr, fov);
        ASSERT_TRUE(g.ok());
        cv::Mat fov_img(g->fvy, g->fvx, CV_32FC3);
        Rng rng(3);
        for (int y = 0; y < fov_img.rows; ++y) {
            for (int x = 0; x < fov_img.cols; ++x) {
                const float l = 5.0f + 40.0f * rng.uniform_float();
                fov_img.at<cv::Vec3f>(y, x) = cv::Vec3f(l, l, l);
            }
        }
        const int sx = g->fvx * 28 / 100;
        const int sy = g->fvy * 22 / 100;
        fov_img.at<cv::Vec3f>(sy, sx) = cv::Vec3f(1e6f, 1e6f, 1e6f);
        fov_img.at<cv::Vec3f>(sy, sx + 1) = cv::Vec3f(1e6f, 1e6f, 1e6f);
        cv::Mat ours = detail::compute_veil(fov_img);
        cv::Mat pcond = test::compute_veil_pcond(fov_img, *g);
        double worst = 0.0;
        double mean = 0.0;
        for (int y = 0; y < fov_img.rows; ++y) {
            for (int x = 0; x < fov_img.cols; ++x) {
                const double a = ours.at<cv::Vec3f>(y, x)[1];
                const double b = pcond.at<cv::Vec3f>(y, x)[1];
                const double e = std::abs(std::log(a / b));
                worst = std::max(worst, e);
                mean += e / (fov_img.rows * fov_img.cols);
            }
        }
        // Next to the source both agree closely (same 1/θ² weight at small angles).
        const double near_ours = ours.at<cv::Vec3f>(sy, sx + 3)[1];
        const double near_pcond = pcond.at<cv::Vec3f>(sy, sx + 3)[1];
        EXPECT_NEAR(near_ours / near_pcond, 1.0, 0.1) << fov;
        EXPECT_LT(mean, std::log(1.1)) << fov;
        EXPECT_LT(worst, std::log(1.35)) << fov;
        std::printf(
            "fov %.0f: veil ours/pcond: mean |log ratio| %.3f, worst %.3f, next to the "
            "source %.3f\n",
            fov,
            mean,
            worst,
            near_ours / near_pcond);
    }
}

// pcond's ceiling loop (pcond3.c mkbrmap / clampf), transcribed: trim every bin to
// T Δb / (ln Ld_max - ln Ld_min) from the current distribution until one pass trims at most
// 2.5% of `stop_total(T)`; give up when the trimmed total falls to 2.5% of the original. pcond
// stops at 2.5% of the original total, we at 2.5% of the current one (see apply_ceiling).
int pcond_ceiling(const detail::BrightnessHistogram& h,
                  bool original_total,
                  std::vector<double>* mod) {
    const double bld = std::log(100.0) - std::log(1.0);
    const double s = (h.bw_max - h.bw_min) / 100.0;
    *mod = h.bins;
    int passes = 0;
    double trimmings = 0.0;
    double mtotal = 0.0;
    do {
        mtotal = 0.0;
        for (double b : *mod) {
            mtotal += b;
        }
        if (mtotal <= h.total * 0.025) {
            return -1;
        }
        const double ceiling = mtotal * s / bld;  // linear: the ratio Ld/Lw cancels
        trimmings = 0.0;
        for (double& b : *mod) {
            if (b > ceiling) {
                trimmings += b - ceiling;
                b = ceiling;
            }
        }
        ++passes;
    } while (trimmings > (original_total ? h.total : mtotal) * 0.025);
    return passes;
}

TEST(WardHistogram, CeilingTrimmingFollowsPcondLoop) {
    detail::BrightnessHistogram h;
    h.bw_min = std::log(1e-2);
    h.bw_max = std::log(1e5);
    h.bins.assign(100, 0.0);
    Rng rng(11);
    for (size_t i = 0; i < h.bins.size(); ++i) {
        // Two peaks: a big dark one and a small bright one.
        const double x = static_cast<double>(i);
        h.bins[i] = 900.0 * std::exp(-0.5 * std::pow((x - 20.0) / 6.0, 2)) +
                    120.0 * std::exp(-0.5 * std::pow((x - 80.0) / 4.0, 2)) +
                    3.0 * rng.uniform_float();
        h.total += h.bins[i];
    }
    h.empty = false;
    WardCurve curve;
    std::vector<double> adjusted;
    int iterations = 0;
    ASSERT_TRUE(detail::apply_ceiling(h, false, &curve, &adjusted, &iterations));
    std::vector<double> ours;
    std::vector<double> pcond;
    const int ours_passes = pcond_ceiling(h, false, &ours);
    const int pcond_passes = pcond_ceiling(h, true, &pcond);
    EXPECT_EQ(iterations, ours_passes);
    EXPECT_LE(pcond_passes, iterations);  // the deviation only ever adds passes
    EXPECT_GT(pcond_passes, 0);
    ASSERT_EQ(adjusted.size(), ours.size());
    for (size_t i = 0; i < ours.size(); ++i) {
        EXPECT_NEAR(adjusted[i], ours[i], 1e-9 * h.total) << i;
        EXPECT_LE(adjusted[i], pcond[i] + 1e-9 * h.total) << i;  // trimmed at least as far
    }
}

TEST(WardHistogram, CeilingNeverExceedsLinearContrast) {
    // Seven decades, most pixels dark: equalisation alone would stretch the dark end.
    Image im = scene(400, 300, [](int x, int y) {
        const double u = x / 399.0;
        return 1e-2 * std::pow(10.0, 7.0 * u * u) * (1.0 + 0.3 * std::sin(0.2 * y));
    });
    WardParams p = linear_display();
    auto r = tonemap_ward(im, p);
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_FALSE(r->report.linear_fallback) << r->report.fallback_reason;
    EXPECT_GT(r->report.ceiling_iterations, 0);
    const WardCurve& c = r->report.curve;
    // Slope of ln Ld against ln Lw, sampled finely: at most 1 plus the 2.5% trimming tolerance.
    double max_slope = 0.0;
    for (double b = c.bw_min; b < c.bw_max - 0.01; b += 0.01) {
        const double s = (std::log(c.display_luminance(std::exp(b + 0.01))) -
                          std::log(c.display_luminance(std::exp(b)))) /
                         0.01;
        max_slope = std::max(max_slope, s);
    }
    EXPECT_LE(max_slope, 1.0 / (1.0 - 0.025) + 1e-6);
    EXPECT_GT(max_slope, 0.9);  // the ceiling is reached somewhere: it is a real bound
}

TEST(WardHistogram, DisplayLuminanceStaysWithinTheDisplayRange) {
    Image im = log_ramp(512, 64, 1e-3, 1e5);
    WardParams p = linear_display();
    p.ld_min = 2.0;
    p.ld_max = 80.0;
    auto r = tonemap_ward(im, p);
    ASSERT_TRUE(r.ok());
    double lo = 1e9;
    double hi = 0.0;
    for (int x = 0; x < 512; ++x) {
        const double ld = display_lum(r->image, p, x, 32);
        lo = std::min(lo, ld);
        hi = std::max(hi, ld);
    }
    EXPECT_GE(lo, p.ld_min - 1e-9);
    EXPECT_LE(hi, p.ld_max + 1e-4);
    EXPECT_LT(lo, 1.05 * p.ld_min);  // both ends of the display are used
    EXPECT_GT(hi, 0.95 * p.ld_max);
    for (const CurvePoint& cp : r->report.curve_points) {
        EXPECT_GE(cp.display_luminance, p.ld_min - 1e-9);
        EXPECT_LE(cp.display_luminance, p.ld_max + 1e-9);
    }
}

TEST(WardHistogram, MonotoneInLuminance) {
    Image im = log_ramp(2048, 4, 1e-4, 1e6);
    for (bool human : {false, true}) {
        WardParams p = linear_display();
        if (human) {
            p.human.contrast = true;
        }
        auto r = tonemap_ward(im, p);
        ASSERT_TRUE(r.ok());
        for (int x = 1; x < 2048; ++x) {
            ASSERT_GE(out_luma(r->image, x, 2), out_luma(r->image, x - 1, 2) - 1e-6)
                << x << " human " << human;
        }
    }
}

TEST(WardHistogram, SceneThatFitsTheDisplayIsMappedLinearly) {
    // 10..500 cd/m²: 50:1, inside the display's 100:1.
    Image im = log_ramp(300, 20, 10.0, 500.0);
    WardParams p = linear_display();
    auto r = tonemap_ward(im, p);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->report.linear_fallback);
    EXPECT_NE(r->report.fallback_reason.find("fits"), std::string::npos);
    // Ld / Lw is one constant over the image.
    const double k0 = display_lum(r->image, p, 0, 10) / 10.0;
    for (int x = 0; x < 300; x += 7) {
        const double lw = 10.0 * std::pow(50.0, x / 299.0);
        EXPECT_NEAR(display_lum(r->image, p, x, 10) / lw, k0, 1e-4 * k0) << x;
    }
    EXPECT_GE(display_lum(r->image, p, 0, 10), p.ld_min - 1e-6);
    EXPECT_LE(display_lum(r->image, p, 299, 10), p.ld_max + 1e-3);
}

TEST(WardHistogram, ZeroConstantAndBadPixels) {
    auto zero = tonemap_ward(Image(32, 32, 3, 0.0f), linear_display());
    ASSERT_TRUE(zero.ok());
    for (float v : zero->image.data()) {
        ASSERT_EQ(v, 0.0f);
    }
    EXPECT_TRUE(zero->report.curve.black);
    auto flat = tonemap_ward(Image(32, 32, 3, 0.3f), linear_display());
    ASSERT_TRUE(flat.ok());
    EXPECT_TRUE(flat->report.linear_fallback);
    const float v0 = flat->image.data()[0];
    EXPECT_GT(v0, 0.0f);
    for (float v : flat->image.data()) {
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_EQ(v, v0);
    }
    Image bad = log_ramp(64, 64, 0.01, 1e4);
    bad.at(1, 1, 0) = std::nanf("");
    bad.at(2, 2, 2) = -1.0f;
    bad.at(3, 3, 1) = -INFINITY;
    WardParams hp = linear_display();
    hp.human = HumanVisibility::all();
    auto r = tonemap_ward(bad, hp);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->report.faults.nonfinite_pixels, 2u);
    EXPECT_EQ(r->report.faults.negative_pixels, 1u);
    for (float v : r->image.data()) {
        ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f);
    }
}

TEST(WardHistogram, PlusInfinityMapsLikeTheBrightestPixelNotToBlack) {
    // Issue #20: +inf (a half EXR written past 65504) was replaced by 0, a black hole in the
    // brightest part of the picture. It is clamped to the image's largest finite value.
    Image im = log_ramp(96, 64, 0.01, 1e4);
    for (int c = 0; c < 3; ++c) {
        im.at(90, 30, c) = INFINITY;
    }
    for (const bool human : {false, true}) {
        WardParams p = linear_display();
        if (human) {
            p.human = HumanVisibility::all();
        }
        auto r = tonemap_ward(im, p);
        ASSERT_TRUE(r.ok()) << r.error();
        EXPECT_EQ(r->report.faults.clamped_pixels, 1u);
        EXPECT_EQ(r->report.faults.nonfinite_pixels, 0u);
        EXPECT_FLOAT_EQ(static_cast<float>(r->report.faults.clamped_to), im.at(95, 30, 0));
        // As bright as the brightest column (x = 95 holds the maximum), far from black.
        EXPECT_GT(out_luma(r->image, 90, 30), 0.9 * out_luma(r->image, 95, 30)) << human;
        EXPECT_GT(out_luma(r->image, 90, 30), 0.5) << human;
    }
}

TEST(WardHuman, ContrastDarkensADimScene) {
    // A dim scene (0.001..10 cd/m²): with the tvi ceiling, less of it is visible (pcond -s).
    Image im = log_ramp(512, 16, 1e-3, 10.0);
    WardParams p = linear_display();
    auto plain = tonemap_ward(im, p);
    p.human.contrast = true;
    auto human = tonemap_ward(im, p);
    ASSERT_TRUE(plain.ok() && human.ok());
    double sum_plain = 0.0;
    double sum_human = 0.0;
    for (int x = 0; x < 512; ++x) {
        sum_plain += out_luma(plain->image, x, 8);
        sum_human += out_luma(human->image, x, 8);
    }
    EXPECT_LT(sum_human, 0.9 * sum_plain);
    EXPECT_TRUE(human->report.applied.contrast);
}

TEST(WardHuman, GlareBrightensAroundSources) {
    // A small 5e4 cd/m² source on a noisy 0.5..2 cd/m² background (noise keeps the histogram,
    // and so the mapping, smooth where the veiled background lands).
    const int n = 256;
    Rng rng(3);
    std::vector<double> noise(static_cast<size_t>(n) * n);
    for (double& v : noise) {
        v = 0.5 + 1.5 * rng.uniform_double();
    }
    Image im = scene(n, n, [&](int x, int y) {
        const bool source = std::abs(x - n / 2) < 3 && std::abs(y - n / 2) < 3;
        return source ? 5e4 : noise[static_cast<size_t>(y) * n + x];
    });
    add_ramp_rows(&im, 0, 24, 1e-3, 0.5);
    WardParams p = linear_display(60.0);
    auto plain = tonemap_ward(im, p);
    p.human.glare = true;
    auto glare = tonemap_ward(im, p);
    ASSERT_TRUE(plain.ok() && glare.ok());
    ASSERT_TRUE(glare->report.applied.glare);
    // Mean gain in display value over a 9x9 window.
    auto gain = [&](int cx, int cy) {
        double g = 0.0;
        for (int y = cy - 4; y <= cy + 4; ++y) {
            for (int x = cx - 4; x <= cx + 4; ++x) {
                g += out_luma(glare->image, x, y) - out_luma(plain->image, x, y);
            }
        }
        return g / 81.0;
    };
    const double near = gain(n / 2 + 12, n / 2);
    const double mid = gain(n / 2 + 60, n / 2);
    const double far = gain(8, n - 8);
    EXPECT_GT(near, 0.02);
    EXPECT_GT(near, mid + 0.02);
    EXPECT_GT(mid, far);
}

TEST(WardHuman, ColourLossDesaturatesDarkRegionsOnly) {
    // Left: saturated colours at 1e-3 cd/m² (scotopic); right: the same at 200 cd/m².
    auto colour = [](int x, int y) -> std::array<float, 3> {
        return (x / 16 + y / 16) % 2 ? std::array<float, 3>{1.0f, 0.1f, 0.1f}
                                     : std::array<float, 3>{0.1f, 0.2f, 1.0f};
    };
    Image im = scene(
        256, 128, [](int x, int) { return x < 128 ? 1e-3 : 200.0; }, colour);
    add_ramp_rows(&im, 0, 16, 1e-6, 1e-3);
    WardParams p = linear_display();
    auto plain = tonemap_ward(im, p);
    p.human.color_loss = true;
    auto loss = tonemap_ward(im, p);
    ASSERT_TRUE(plain.ok() && loss.ok());
    ASSERT_TRUE(loss->report.applied.color_loss) << loss->report.notes.size();
    auto saturation = [](const Image& o, int x, int y) {
        const float* q = o.pixel(x, y);
        const float mx = std::max({q[0], q[1], q[2]});
        const float mn = std::min({q[0], q[1], q[2]});
        return mx > 0.0f ? (mx - mn) / mx : 0.0f;
    };
    EXPECT_GT(saturation(plain->image, 40, 40), 0.3f);
    EXPECT_LT(saturation(loss->image, 40, 40), 0.01f);  // below 5.62e-3 cd/m²: grey
    for (int x = 160; x < 256; x += 9) {
        for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(loss->image.at(x, 64, c), plain->image.at(x, 64, c), 1e-6);
        }
    }
}

TEST(WardHuman, AcuityBlursDarkRegionsOnly) {
    // A fine checkerboard over a dark half (1e-3 cd/m², ~2 cycles/degree resolvable) and a
    // bright half (1000 cd/m², ~48). At 20° over 512 pixels, 25.6 pixels per degree.
    auto lum = [](int x, int y) {
        const double base = x < 256 ? 1e-3 : 1e3;
        return base * (((x / 2 + y / 2) % 2) ? 1.5 : 0.5);
    };
    Image im = scene(512, 256, lum);
    add_ramp_rows(&im, 0, 32, 1e-6, 1e-3);
    WardParams p = linear_display(20.0);
    auto plain = tonemap_ward(im, p);
    p.human.acuity = true;
    auto blur = tonemap_ward(im, p);
    ASSERT_TRUE(plain.ok() && blur.ok());
    ASSERT_TRUE(blur->report.applied.acuity);
    auto contrast = [](const Image& o, int x0) {
        double lo = 1e9;
        double hi = 0.0;
        for (int y = 100; y < 140; ++y) {
            for (int x = x0; x < x0 + 40; ++x) {
                const double l = out_luma(o, x, y);
                lo = std::min(lo, l);
                hi = std::max(hi, l);
            }
        }
        return (hi - lo) / (hi + lo);
    };
    EXPECT_GT(contrast(plain->image, 60), 0.1);
    EXPECT_LT(contrast(blur->image, 60), 0.2 * contrast(plain->image, 60));
    EXPECT_NEAR(contrast(blur->image, 420), contrast(plain->image, 420), 1e-6);
}

TEST(WardHuman, AllOptionsAreDeterministicAcrossThreadCounts) {
    Image im = log_ramp(300, 200, 1e-4, 1e5);
    WardParams p = linear_display();
    p.human = HumanVisibility::all();
    p.threads = 1;
    auto a = tonemap_ward(im, p);
    p.threads = 0;
    auto b = tonemap_ward(im, p);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->image.data().size(), b->image.data().size());
    for (size_t i = 0; i < a->image.data().size(); ++i) {
        ASSERT_EQ(a->image.data()[i], b->image.data()[i]) << i;
    }
}

TEST(Ward, ScaleAndFieldOfViewAreReported) {
    Image im = log_ramp(200, 100, 1e-2, 1e4);
    im.metadata().set(kMetaView, "-vtv -vh 30 -vv 15");
    WardParams p;
    auto r = tonemap_ward(im, p);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->report.fov_source, "VIEW metadata");
    EXPECT_EQ(r->report.foveal_width, 31);  // 2 tan 15° / 1° = 30.7
    EXPECT_EQ(r->report.scale, 179.0);
    EXPECT_NEAR(r->report.world_max, 1e4, 0.02e4);
    p.scale = 17.9;  // ten times dimmer
    auto d = tonemap_ward(im, p);
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(d->report.world_max, 1e3, 0.02e3);
}

TEST(Ward, InvalidParametersAreErrors) {
    Image im(4, 4, 3, 1.0f);
    WardParams p;
    p.ld_min = 0.0;
    EXPECT_EQ(tonemap_ward(im, p).error().code, ErrorCode::kInvalidArgument);
    p = {};
    p.ld_max = 0.5;
    EXPECT_EQ(tonemap_ward(im, p).error().code, ErrorCode::kInvalidArgument);
    p = {};
    p.fov_degrees = 0.0;
    EXPECT_EQ(tonemap_ward(im, p).error().code, ErrorCode::kInvalidArgument);
    p = {};
    p.scale = -1.0;
    EXPECT_EQ(tonemap_ward(im, p).error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(tonemap_ward(Image(4, 4, 2), WardParams{}).error().code, ErrorCode::kUnsupported);
}

}  // namespace
}  // namespace hdr::tonemap

namespace hdr::tonemap {
namespace {

// Acuity's level-1 rows are made during the in-place pass, band by band (128 rows each): a
// picture several bands tall, with an odd height, dark enough for acuity everywhere, must come
// out the same in place (consuming overload) and out of place, on 1 and 2 threads.
TEST(Ward, AcuityInPlaceAcrossBandsMatchesOutOfPlace) {
    Image im = scene(161, 523, [](int x, int y) {
        // Fine stripes (a 2-pixel period, which acuity blurs) over a dim, slowly varying room.
        return (0.02 + 0.01 * std::sin(0.05 * y)) * (((x + y) & 1) ? 1.6 : 0.4) *
               (1.0 + 300.0 * (y > 400 && x < 20));
    });
    WardParams p = linear_display(6.0);  // about 27 pixels per degree: acuity applies
    p.human.acuity = true;
    auto ref = tonemap_ward(im, p);
    ASSERT_TRUE(ref.ok()) << ref.error();
    ASSERT_TRUE(ref->report.applied.acuity);
    for (int threads : {1, 2}) {
        p.threads = threads;
        Image copy = im;
        auto moved = tonemap_ward(std::move(copy), p);
        ASSERT_TRUE(moved.ok());
        ASSERT_EQ(ref->image.data().size(), moved->image.data().size());
        for (size_t i = 0; i < ref->image.data().size(); ++i) {
            ASSERT_EQ(ref->image.data()[i], moved->image.data()[i]) << i << " threads " << threads;
        }
    }
    // And it did blur: neighbouring stripes are closer than in the plain mapping.
    p.human.acuity = false;
    auto plain = tonemap_ward(im, p);
    ASSERT_TRUE(plain.ok());
    for (int y : {127, 128, 129, 255, 256, 300}) {
        const double blur = std::abs(out_luma(ref->image, 80, y) - out_luma(ref->image, 81, y));
        const double sharp =
            std::abs(out_luma(plain->image, 80, y) - out_luma(plain->image, 81, y));
        EXPECT_LT(blur, 0.5 * sharp) << y;
    }
}

TEST(Ward, ConsumingOverloadGivesIdenticalResults) {
    for (int channels : {3, 4}) {
        Image im = log_ramp(200, 120, 1e-4, 1e5);
        if (channels == 4) {
            Image rgba(200, 120, 4, 1.0f);
            for (int y = 0; y < 120; ++y) {
                for (int x = 0; x < 200; ++x) {
                    for (int c = 0; c < 3; ++c) {
                        rgba.at(x, y, c) = im.at(x, y, c);
                    }
                }
            }
            im = rgba;
        }
        im.at(5, 5, 0) = std::nanf("");
        im.at(6, 6, 1) = -2.0f;
        WardParams p = linear_display();
        p.human = HumanVisibility::all();
        auto ref = tonemap_ward(im, p);
        Image copy = im;
        auto moved = tonemap_ward(std::move(copy), p);
        ASSERT_TRUE(ref.ok() && moved.ok());
        EXPECT_EQ(moved->report.faults.nonfinite_pixels, 1u);
        EXPECT_EQ(moved->report.faults.negative_pixels, 1u);
        ASSERT_EQ(ref->image.channels(), 3);
        ASSERT_EQ(moved->image.channels(), 3);
        for (size_t i = 0; i < ref->image.data().size(); ++i) {
            ASSERT_EQ(ref->image.data()[i], moved->image.data()[i]) << i;
        }
    }
}

}  // namespace
}  // namespace hdr::tonemap

namespace hdr::tonemap {
namespace {

TEST(Ward, GreyInputMatchesNeutralRgb) {
    // Colour loss is the identity on neutral colours (the scotopic weights sum to 1), so a
    // 1-channel image and its RGB copy must map to the same display values, all options on.
    Image rgb = log_ramp(160, 90, 1e-4, 1e5);
    Image grey(160, 90, 1);
    for (int y = 0; y < 90; ++y) {
        for (int x = 0; x < 160; ++x) {
            grey.at(x, y) = rgb.at(x, y, 1);
        }
    }
    WardParams p = linear_display();
    p.human = HumanVisibility::all();
    auto a = tonemap_ward(rgb, p);
    auto b = tonemap_ward(std::move(grey), p);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(b->image.channels(), 1);
    for (int y = 0; y < 90; y += 3) {
        for (int x = 0; x < 160; x += 3) {
            ASSERT_NEAR(b->image.at(x, y), a->image.at(x, y, 1), 2e-5) << x << "," << y;
        }
    }
}

}  // namespace
}  // namespace hdr::tonemap

namespace hdr::tonemap {
namespace {

TEST(Ward, TinyImagesAreValid) {
    for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 7}, std::pair{9, 1}, std::pair{2, 2}}) {
        Image im = log_ramp(std::max(w, 2), h, 1e-3, 1e4);
        if (w == 1) {
            im = Image::from_view(im.view().crop(0, 0, 1, h));
        }
        WardParams p;
        p.human = HumanVisibility::all();
        auto r = tonemap_ward(im, p);
        ASSERT_TRUE(r.ok()) << w << "x" << h;
        EXPECT_EQ(r->image.width(), im.width());
        for (float v : r->image.data()) {
            ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f) << w << "x" << h;
        }
    }
}

}  // namespace
}  // namespace hdr::tonemap
