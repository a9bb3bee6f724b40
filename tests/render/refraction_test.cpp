// SPDX-License-Identifier: MIT
// The refractive connections of the renderer's next-event estimation through a smooth boundary
// (a private header of libhdr/src/render): they must refract into the requested direction and
// their Jacobians must match finite differences of the exact map.

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "../../libhdr/src/render/refraction_impl.h"

namespace hdr::render::detail {
namespace {

// Outgoing direction of the ray x + t d through the vertical cylinder's side (the exact map).
Vec3d side_map(const Vec3d& x, double r, const Vec3d& d, double eta) {
    double a = d.x() * d.x() + d.z() * d.z();
    double b = x.x() * d.x() + x.z() * d.z();
    double c = x.x() * x.x() + x.z() * x.z() - r * r;
    double s = (-b + std::sqrt(b * b - a * c)) / a;
    Vec3d y = x + s * d;
    Vec3d n(y.x() / r, 0.0, y.z() / r);
    Vec3d w;
    EXPECT_TRUE(refract_out(d, n, eta, &w));
    return w;
}

// |dw/dd| by central differences along two tangents of d.
template <typename Map>
double numeric_jacobian(const Vec3d& d, Map map) {
    Vec3d t1 = d.cross(Vec3d(0.3, 0.9, 0.1)).normalized();
    Vec3d t2 = d.cross(t1);
    const double h = 1e-5;
    Vec3d wa = (map((d + h * t1).normalized()) - map((d - h * t1).normalized())) / (2 * h);
    Vec3d wb = (map((d + h * t2).normalized()) - map((d - h * t2).normalized())) / (2 * h);
    return wa.cross(wb).norm();
}

TEST(RefractiveConnection, PlaneRefractsIntoTheLightWithEtenduesJacobian) {
    const double eta = 1.345;
    const Vec3d n(0.0, 1.0, 0.0);
    const Vec3d x(0.2, -0.05, 0.1);
    for (const Vec3d& w : {Vec3d(0.0, 1.0, 0.0),
                           Vec3d(-0.6, 0.7, 0.45).normalized(),
                           Vec3d(0.9, 0.2, -0.1).normalized()}) {
        RefractiveConnection c;
        ASSERT_TRUE(connect_through_plane(x, n, 0.05, w, eta, &c));
        EXPECT_NEAR(c.y.y(), 0.0, 1e-12);
        EXPECT_NEAR((c.y - x - c.s * c.d).norm(), 0.0, 1e-12);
        Vec3d out;
        ASSERT_TRUE(refract_out(c.d, n, eta, &out));
        EXPECT_NEAR((out - w).norm(), 0.0, 1e-9);
        double num = numeric_jacobian(c.d, [&](const Vec3d& d) {
            Vec3d o;
            refract_out(d, n, eta, &o);
            return o;
        });
        EXPECT_NEAR(c.jacobian / num, 1.0, 1e-5) << w.transpose();
    }
    RefractiveConnection c;
    EXPECT_FALSE(connect_through_plane(x, n, 0.05, Vec3d(0.0, -1.0, 0.0), eta, &c));
}

TEST(RefractiveConnection, CylinderSideSolvesTheSpecularConstraint) {
    const double eta = 1.345, r = 35.0;
    for (const Vec3d& x :
         {Vec3d(34.9, 10.0, 0.3), Vec3d(-20.0, 3.0, 28.3), Vec3d(0.0, 0.0, -34.0)}) {
        for (const Vec3d& w0 : {Vec3d(-0.6, 0.7, 0.45),
                                Vec3d(1.0, 0.1, 0.2),
                                Vec3d(0.1, -0.3, -1.0),
                                Vec3d(-0.7, 0.0, 0.7)}) {
            const Vec3d w = w0.normalized();
            RefractiveConnection c;
            double alpha = std::atan2(x.z(), x.x());
            Vec3d n_x(std::cos(alpha), 0.0, std::sin(alpha));
            bool ok = connect_through_cylinder_side(x, 0.0, 0.0, r, w, eta, 0.1, &c);
            if (w.dot(n_x) < 0.0) {
                EXPECT_FALSE(ok) << "the light is behind the near side";
                continue;
            }
            if (!ok && w.dot(n_x) < 0.15) {
                continue;  // grazing: the exit may lie beyond where w can leave
            }
            ASSERT_TRUE(ok) << x.transpose() << " / " << w.transpose();
            EXPECT_NEAR(std::hypot(c.y.x(), c.y.z()), r, 1e-9);
            EXPECT_NEAR((c.y - x - c.s * c.d).norm(), 0.0, 1e-9);
            EXPECT_NEAR((side_map(x, r, c.d, eta) - w).norm(), 0.0, 1e-8);
            double num =
                numeric_jacobian(c.d, [&](const Vec3d& d) { return side_map(x, r, d, eta); });
            EXPECT_NEAR(c.jacobian / num, 1.0, 1e-5);
        }
    }
}

TEST(RefractiveConnection, CylinderJacobianHasTheCurvatureTerm) {
    // Far from the wall the curvature term is large; it vanishes as x approaches it, where the
    // plane's eta² cos θ_i / cos θ_o holds.
    const double eta = 1.5, r = 1.0;
    const Vec3d w = Vec3d(0.5, 0.3, 0.2).normalized();
    RefractiveConnection near_wall, deeper;
    ASSERT_TRUE(connect_through_cylinder_side(
        Vec3d(1.0 - 1e-7, 0.0, 0.0), 0.0, 0.0, r, w, eta, 0.1, &near_wall));
    ASSERT_TRUE(
        connect_through_cylinder_side(Vec3d(0.97, 0.0, 0.0), 0.0, 0.0, r, w, eta, 0.1, &deeper));
    Vec3d n(near_wall.y.x(), 0.0, near_wall.y.z());
    double plane = eta * eta * near_wall.cos_i / w.dot(n);
    EXPECT_NEAR(near_wall.jacobian / plane, 1.0, 1e-5);
    Vec3d n2(deeper.y.x(), 0.0, deeper.y.z());
    EXPECT_GT(std::abs(deeper.jacobian / (eta * eta * deeper.cos_i / w.dot(n2)) - 1.0), 1e-3);
}

}  // namespace
}  // namespace hdr::render::detail
