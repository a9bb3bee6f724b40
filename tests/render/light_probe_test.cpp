// SPDX-License-Identifier: MIT
#include "hdr/render/light_probe.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "hdr/core/rng.h"
#include "hdr/io/image_io.h"

#include "support/test_support.h"

namespace hdr::render {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

// ∫ pdf dω over the sphere by a fine midpoint rule in (cos θ, φ) (equal-area cells).
double integrate_pdf(const LightProbe& p, int n_mu, int n_phi) {
    double sum = 0.0;
    for (int i = 0; i < n_mu; ++i) {
        double mu = -1.0 + 2.0 * (i + 0.5) / n_mu;
        double s = std::sqrt(1.0 - mu * mu);
        for (int j = 0; j < n_phi; ++j) {
            double phi = 2.0 * std::numbers::pi * (j + 0.5) / n_phi;
            Vector3f d(static_cast<float>(s * std::cos(phi)),
                       static_cast<float>(mu),
                       static_cast<float>(s * std::sin(phi)));
            sum += p.pdf(d);
        }
    }
    return sum * 4.0 * std::numbers::pi / (static_cast<double>(n_mu) * n_phi);
}

// A synthetic probe: a smooth gradient plus a small bright spot.
Image synthetic(ProbeMapping m, int w) {
    int h = m == ProbeMapping::kAngular ? w : w / 2;
    Image im(w, h, 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            Vector3f d;
            bool ok = image_to_direction(m, Vector2f((x + 0.5f) / w, (y + 0.5f) / h), &d);
            float v = ok ? 0.2f + 0.5f * (d.y() + 1.0f) : 0.0f;
            if (ok && d.dot(Vector3f(0.6f, 0.64f, -0.48f)) > 0.995f) {
                v += 50.0f;
            }
            im.at(x, y, 0) = v;
            im.at(x, y, 1) = 0.8f * v;
            im.at(x, y, 2) = 0.5f * v + 0.1f;
        }
    }
    return im;
}

TEST(ProbeMapping, AngularMapFollowsDebevecsFormula) {
    // Centre = −Z (forward); +Y is the top of the image; +X the right; the rim is +Z.
    Vector2f c = direction_to_image(ProbeMapping::kAngular, Vector3f(0, 0, -1));
    EXPECT_NEAR(c.x(), 0.5f, 1e-6f);
    EXPECT_NEAR(c.y(), 0.5f, 1e-6f);
    Vector2f up = direction_to_image(ProbeMapping::kAngular, Vector3f(0, 1, 0));
    EXPECT_NEAR(up.x(), 0.5f, 1e-6f);
    EXPECT_NEAR(up.y(), 0.25f, 1e-6f);  // r = 1/4: half-way from the centre to the top
    Vector2f right = direction_to_image(ProbeMapping::kAngular, Vector3f(1, 0, 0));
    EXPECT_NEAR(right.x(), 0.75f, 1e-6f);
    // r = arccos(−D_z) / (2π √(D_x² + D_y²)) for an arbitrary direction.
    Vector3f d = Vector3f(0.3f, -0.4f, 0.6f).normalized();
    float r = std::acos(-d.z()) / (2 * std::numbers::pi_v<float> * std::hypot(d.x(), d.y()));
    Vector2f st = direction_to_image(ProbeMapping::kAngular, d);
    EXPECT_NEAR(st.x(), 0.5f + r * d.x(), 1e-6f);
    EXPECT_NEAR(st.y(), 1.0f - (0.5f + r * d.y()), 1e-6f);
}

TEST(ProbeMapping, RoundTripsBothMappings) {
    Rng rng(3);
    for (ProbeMapping m : {ProbeMapping::kAngular, ProbeMapping::kLatLong}) {
        for (int i = 0; i < 1000; ++i) {
            float z = 1.0f - 2.0f * rng.uniform_float();
            float phi = 2.0f * std::numbers::pi_v<float> * rng.uniform_float();
            float s = std::sqrt(1.0f - z * z);
            Vector3f d(s * std::cos(phi), s * std::sin(phi), z);
            if (d.z() > 0.999f) {
                continue;  // the angular map's rim point is singular
            }
            Vector3f back;
            ASSERT_TRUE(image_to_direction(m, direction_to_image(m, d), &back));
            EXPECT_LT((back - d).norm(), 2e-3f) << to_string(m) << " " << d.transpose();
        }
    }
    Vector3f zenith;
    image_to_direction(ProbeMapping::kLatLong, Vector2f(0.3f, 0.0f), &zenith);
    EXPECT_NEAR(zenith.y(), 1.0f, 1e-6f);  // lat-long top row = up
}

TEST(ProbeMapping, SolidAngleDensityIntegratesTo4Pi) {
    for (ProbeMapping m : {ProbeMapping::kAngular, ProbeMapping::kLatLong}) {
        double sum = 0.0;
        constexpr int kN = 1000;
        for (int j = 0; j < kN; ++j) {
            for (int i = 0; i < kN; ++i) {
                sum += solid_angle_density(m, Vector2f((i + 0.5f) / kN, (j + 0.5f) / kN));
            }
        }
        EXPECT_NEAR(sum / (kN * kN), 4.0 * std::numbers::pi, 2e-3) << to_string(m);
    }
}

TEST(LightProbe, PdfIntegratesToOneAndMatchesSampling) {
    for (ProbeMapping m : {ProbeMapping::kAngular, ProbeMapping::kLatLong}) {
        auto probe = LightProbe::create(synthetic(m, 128), m, "synthetic");
        ASSERT_TRUE(probe.ok()) << probe.error();
        EXPECT_NEAR(integrate_pdf(*probe, 1500, 3000), 1.0, 5e-3) << to_string(m);
        // Importance-sampled mean radiance agrees with the exact pixel sum, and the pdf a
        // sample reports is pdf() of its direction.
        Rng rng(9);
        double est = 0.0;
        constexpr int kN = 200000;
        for (int i = 0; i < kN; ++i) {
            auto s = probe->sample(rng.uniform_float(), rng.uniform_float());
            ASSERT_GT(s.pdf, 0.0f);
            if (i < 1000) {
                EXPECT_NEAR(probe->pdf(s.direction) / s.pdf, 1.0f, 1e-3f);
            }
            est += s.radiance[0] / s.pdf / (4 * std::numbers::pi) / kN;
        }
        EXPECT_NEAR(est / probe->mean_radiance()[0], 1.0, 0.01) << to_string(m);
    }
}

TEST(LightProbe, RejectsImagesThatAreNotProbes) {
    Image wrong(300, 200, 3, 1.0f);
    auto m = probe_mapping_from_shape(wrong, "wrong.hdr");
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().code, ErrorCode::kUnsupported);
    EXPECT_NE(m.error().message.find("wrong.hdr"), std::string::npos);
    EXPECT_FALSE(LightProbe::create(wrong, ProbeMapping::kAngular, "wrong.hdr").ok());
    EXPECT_FALSE(LightProbe::create(Image(64, 64, 3), ProbeMapping::kLatLong, "x").ok());
    Image neg(8, 4, 3, 1.0f);
    neg.at(1, 1, 1) = -1.0f;
    EXPECT_FALSE(LightProbe::create(neg, ProbeMapping::kLatLong, "neg.hdr").ok());
    EXPECT_FALSE(probe_mapping_from_shape(Image(8, 8, 1), "grey.hdr").ok());
}

TEST(ConvertProbe, RoundTripKeepsSmoothContent) {
    // Lat-long -> angular -> lat-long on a smooth probe (no spot) stays within a few percent
    // away from the angular map's singular rim (+Z).
    Image ll(256, 128, 3);
    for (int y = 0; y < 128; ++y) {
        for (int x = 0; x < 256; ++x) {
            Vector3f d;
            image_to_direction(
                ProbeMapping::kLatLong, Vector2f((x + 0.5f) / 256, (y + 0.5f) / 128), &d);
            for (int c = 0; c < 3; ++c) {
                ll.at(x, y, c) = 1.0f + 0.5f * d[c];
            }
        }
    }
    auto an = convert_probe(ll, ProbeMapping::kLatLong, ProbeMapping::kAngular, 256);
    ASSERT_TRUE(an.ok()) << an.error();
    auto back = convert_probe(*an, ProbeMapping::kAngular, ProbeMapping::kLatLong, 256);
    ASSERT_TRUE(back.ok());
    for (int y = 4; y < 124; ++y) {
        for (int x = 0; x < 256; ++x) {
            Vector3f d;
            image_to_direction(
                ProbeMapping::kLatLong, Vector2f((x + 0.5f) / 256, (y + 0.5f) / 128), &d);
            if (d.z() > 0.7f) {
                continue;
            }
            for (int c = 0; c < 3; ++c) {
                ASSERT_NEAR(back->at(x, y, c), ll.at(x, y, c), 0.03f) << x << "," << y;
            }
        }
    }
    EXPECT_FALSE(convert_probe(ll, ProbeMapping::kAngular, ProbeMapping::kLatLong, 64).ok());
    EXPECT_FALSE(convert_probe(ll, ProbeMapping::kLatLong, ProbeMapping::kLatLong, 63).ok());
}

// Mean luminance over the cap of directions within `deg` of `axis`.
double cap_luminance(const LightProbe& p, const Vector3f& axis, float deg = 45.0f) {
    Rng rng(1);
    double sum = 0.0;
    int n = 0;
    while (n < 20000) {
        float z = 1.0f - 2.0f * rng.uniform_float();
        float phi = 2.0f * std::numbers::pi_v<float> * rng.uniform_float();
        float s = std::sqrt(1.0f - z * z);
        Vector3f d(s * std::cos(phi), s * std::sin(phi), z);
        if (d.dot(axis) < std::cos(deg * std::numbers::pi_v<float> / 180)) {
            continue;
        }
        auto c = p.eval(d);
        sum += luminance_rec709(c[0], c[1], c[2]);
        ++n;
    }
    return sum / n;
}

TEST(LightProbe, GraceCathedralIsUprightAndMatchesItsReadme) {
    auto im = io::read_image(test::shared_data("probes/grace_probe.hdr"));
    ASSERT_TRUE(im.ok()) << im.error();
    auto m = probe_mapping_from_shape(*im, "grace_probe.hdr");
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(*m, ProbeMapping::kAngular);
    auto p = LightProbe::create(*im, *m, "grace_probe.hdr");
    ASSERT_TRUE(p.ok());
    // The vault with its lit windows is up (+Y); the dark stone floor is down.
    double up = cap_luminance(*p, Vector3f(0, 1, 0));
    double down = cap_luminance(*p, Vector3f(0, -1, 0));
    EXPECT_GT(up, 2.0 * down) << "up " << up << " down " << down;
    // Solid-angle-weighted mean radiance from the data README: (0.714, 0.394, 0.488).
    auto mean = p->mean_radiance();
    EXPECT_NEAR(mean[0], 0.714, 0.01);
    EXPECT_NEAR(mean[1], 0.394, 0.01);
    EXPECT_NEAR(mean[2], 0.488, 0.01);
    EXPECT_NEAR(integrate_pdf(*p, 1000, 2000), 1.0, 5e-3);
}

TEST(LightProbe, StudioLatLongIsUprightAndMatchesItsReadme) {
    auto im = io::read_image(test::shared_data("probes/studio_small_03_1k.hdr"));
    ASSERT_TRUE(im.ok()) << im.error();
    auto m = probe_mapping_from_shape(*im, "studio_small_03_1k.hdr");
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(*m, ProbeMapping::kLatLong);
    auto p = LightProbe::create(*im, *m, "studio");
    ASSERT_TRUE(p.ok());
    // A black studio ceiling above, a white lit floor (cyclorama) below.
    double up = cap_luminance(*p, Vector3f(0, 1, 0), 30.0f);
    double down = cap_luminance(*p, Vector3f(0, -1, 0), 30.0f);
    EXPECT_GT(down, 3.0 * up) << "up " << up << " down " << down;
    auto mean = p->mean_radiance();  // README: (1.968, 2.261, 2.549)
    EXPECT_NEAR(mean[0], 1.968, 0.02);
    EXPECT_NEAR(mean[1], 2.261, 0.02);
    EXPECT_NEAR(mean[2], 2.549, 0.02);
    EXPECT_NEAR(integrate_pdf(*p, 1000, 2000), 1.0, 5e-3);
    // Converting to an angular map keeps the mean radiance (area-averaging filter).
    auto an = convert_probe(*im, ProbeMapping::kLatLong, ProbeMapping::kAngular, 512);
    ASSERT_TRUE(an.ok());
    auto pa = LightProbe::create(*an, ProbeMapping::kAngular, "studio angular");
    ASSERT_TRUE(pa.ok());
    EXPECT_NEAR(pa->mean_radiance()[1] / mean[1], 1.0, 0.02);
}

}  // namespace
}  // namespace hdr::render

namespace hdr::render {
namespace {

using Eigen::Vector3f;

TEST(LightProbe, CreateTellsTheMappingFromTheShape) {
    Image square(16, 16, 3);
    Image wide(32, 16, 3);
    square.at(8, 8, 1) = 1.0f;
    wide.at(3, 5, 0) = 2.0f;
    for (const auto& [image, mapping] :
         {std::pair{square, ProbeMapping::kAngular}, std::pair{wide, ProbeMapping::kLatLong}}) {
        auto told = LightProbe::create(image, "probe");
        ASSERT_TRUE(told.ok()) << told.error();
        EXPECT_EQ(told->mapping(), mapping);
        auto given = LightProbe::create(image, mapping, "probe");
        ASSERT_TRUE(given.ok());
        EXPECT_EQ(told->mean_radiance(), given->mean_radiance());
    }
    auto strip = LightProbe::create(Image(48, 16, 3), "strip");  // 3:1, neither mapping
    ASSERT_FALSE(strip.ok());
    EXPECT_EQ(strip.error().code, ErrorCode::kUnsupported);
    EXPECT_EQ(strip.error().message.rfind("strip: ", 0), 0u) << strip.error();
}

}  // namespace
}  // namespace hdr::render
