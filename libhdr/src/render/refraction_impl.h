// SPDX-License-Identifier: MIT
#pragma once

// Refractive connections for next-event estimation through a smooth dielectric boundary
// (renderer.cpp): from a point x inside a body of relative index eta > 0 to a distant light in
// direction w outside, find the inside direction d whose refraction at the exit point y leaves
// along w, and the Jacobian |dw/dd| that turns the light's solid-angle pdf into one over d.
//
// - Plane (a box or slab face, a cylinder cap): d is the inverse refraction of w, the same for
//   every x; |dw/dd| = eta² cos θ_i / cos θ_o (conservation of étendue n² cos θ dA dω across a
//   refracting interface, e.g. Veach 1997 §5.2 / Walter et al. 2009, "Single scattering in
//   refractive media with triangle mesh boundaries", SIGGRAPH, eq. 5 for the planar case).
// - Cylinder side (vertical axis): the exit normal depends on y, so y's azimuth φ solves a 1-D
//   equation (the specular constraint of Hanika et al. 2015, "Manifold next event estimation",
//   reduced to one unknown), solved by a secant iteration inside a window around x's own
//   azimuth where the solution is unique (see connect_through_cylinder_side); |dw/dd| includes
//   the curvature term and is computed by forward-mode differentiation of the exact map d → w.
//
// Double precision: this runs only near the boundary, and the Jacobian differentiates through
// an intersection.

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hdr::render::detail {

using Vec3d = Eigen::Vector3d;

// Unpolarised Fresnel reflectance of a smooth interface for the cosine of incidence cos_i and
// relative index eta = n_t / n_i (Born & Wolf §1.5.3); 1 under total internal reflection.
// `cos_t` receives the cosine of the refracted direction (0 under total internal reflection).
inline float fresnel_dielectric(float cos_i, float eta, float* cos_t) {
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) {
        *cos_t = 0.0f;
        return 1.0f;
    }
    float ct = std::sqrt(1.0f - sin2_t);
    *cos_t = ct;
    float rs = (cos_i - eta * ct) / (cos_i + eta * ct);
    float rp = (eta * cos_i - ct) / (eta * cos_i + ct);
    return 0.5f * (rs * rs + rp * rp);
}

struct RefractiveConnection {
    Vec3d d;                // unit inside direction from x
    Vec3d y;                // exit point
    double s = 0.0;         // |y − x|
    double cos_i = 0.0;     // d · n at y (inside)
    double jacobian = 0.0;  // |dw / dd| (solid angle outside per solid angle inside)
};

// The direction leaving a boundary with outward unit normal n when unit d (d·n > 0) crosses it
// from inside (index eta relative to outside); false on total internal reflection.
inline bool refract_out(const Vec3d& d, const Vec3d& n, double eta, Vec3d* w) {
    double cos_i = d.dot(n);
    double sin2_o = eta * eta * (1.0 - cos_i * cos_i);
    if (!(cos_i > 0.0) || sin2_o >= 1.0) {
        return false;
    }
    *w = eta * d + (std::sqrt(1.0 - sin2_o) - eta * cos_i) * n;
    return true;
}

// The inside direction that refracts into w through a face of outward normal n (tangential
// components scale by 1/eta); false if w does not leave through the face or none exists.
inline bool refract_in(const Vec3d& w, const Vec3d& n, double eta, Vec3d* d, double* cos_i) {
    double cos_o = w.dot(n);
    if (!(cos_o > 1e-6)) {
        return false;
    }
    Vec3d dt = (w - cos_o * n) / eta;
    double sin2_i = dt.squaredNorm();
    if (sin2_i >= 1.0) {
        return false;
    }
    *cos_i = std::sqrt(1.0 - sin2_i);
    *d = dt + *cos_i * n;
    return true;
}

// Through the plane with outward unit normal n at distance `delta` > 0 from x.
inline bool connect_through_plane(const Vec3d& x,
                                  const Vec3d& n,
                                  double delta,
                                  const Vec3d& w,
                                  double eta,
                                  RefractiveConnection* c) {
    double cos_i;
    if (!refract_in(w, n, eta, &c->d, &cos_i)) {
        return false;
    }
    c->cos_i = cos_i;
    c->s = delta / cos_i;
    c->y = x + c->s * c->d;
    c->jacobian = eta * eta * cos_i / w.dot(n);
    return true;
}

// A value with two partial derivatives (forward-mode automatic differentiation).
struct Dual2 {
    double v = 0.0, da = 0.0, db = 0.0;
};

inline Dual2 operator+(Dual2 p, Dual2 q) {
    return {p.v + q.v, p.da + q.da, p.db + q.db};
}

inline Dual2 operator-(Dual2 p, Dual2 q) {
    return {p.v - q.v, p.da - q.da, p.db - q.db};
}

inline Dual2 operator*(Dual2 p, Dual2 q) {
    return {p.v * q.v, p.da * q.v + p.v * q.da, p.db * q.v + p.v * q.db};
}

inline Dual2 operator*(double k, Dual2 p) {
    return {k * p.v, k * p.da, k * p.db};
}

inline Dual2 operator/(Dual2 p, Dual2 q) {
    double inv = 1.0 / q.v;
    double r = p.v * inv;
    return {r, (p.da - r * q.da) * inv, (p.db - r * q.db) * inv};
}

inline Dual2 dsqrt(Dual2 p) {
    double r = std::sqrt(p.v);
    double k = r > 0.0 ? 0.5 / r : 0.0;
    return {r, p.da * k, p.db * k};
}

// |dw/dd| at unit d for the exit through the side of the vertical cylinder (centre axis through
// (cx, cz), radius radius) from x inside: the exact map d → y (far root of the ray–cylinder
// quadratic) → n(y) → w, differentiated along two tangent directions of d.
inline double cylinder_side_jacobian(
    const Vec3d& x, double cx, double cz, double radius, const Vec3d& d0, double eta) {
    Vec3d t1 = std::abs(d0.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
    t1 = (t1 - t1.dot(d0) * d0).normalized();
    Vec3d t2 = d0.cross(t1);
    Dual2 d[3];
    for (int k = 0; k < 3; ++k) {
        d[k] = {d0[k], t1[k], t2[k]};
    }
    Dual2 len = dsqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (auto& e : d) {
        e = e / len;
    }
    const double px = x.x() - cx, pz = x.z() - cz;
    Dual2 a = d[0] * d[0] + d[2] * d[2];
    Dual2 b = px * d[0] + pz * d[2];
    const double cc = px * px + pz * pz - radius * radius;
    Dual2 s = (dsqrt(b * b - cc * a) - b) / a;
    Dual2 nx = (1.0 / radius) * (Dual2{px} + s * d[0]);
    Dual2 nz = (1.0 / radius) * (Dual2{pz} + s * d[2]);
    Dual2 cos_i = d[0] * nx + d[2] * nz;
    Dual2 cos_o = dsqrt(Dual2{1.0} - (eta * eta) * (Dual2{1.0} - cos_i * cos_i));
    Dual2 k = cos_o - eta * cos_i;
    Dual2 w[3] = {eta * d[0] + k * nx, eta * d[1], eta * d[2] + k * nz};
    Vec3d wa(w[0].da, w[1].da, w[2].da);
    Vec3d wb(w[0].db, w[1].db, w[2].db);
    return wa.cross(wb).norm();
}

// Through the side of the vertical cylinder (axis through (cx, cz), radius `radius`) from x
// inside at horizontal distance rho = |x_h − c| from the axis. The exit azimuth φ must satisfy
// F(φ) = (x_h + s(φ) d_h(φ)) · t(φ) = 0, where n(φ) = (cos φ, 0, sin φ), t(φ) = (−sin φ, 0,
// cos φ), d(φ) = refract_in(w, n(φ)) and s(φ) = (radius − x_h · n) / (d · n). It is searched
// in |φ − α| <= window, α = x's azimuth. For
// radius − rho <= 0.03 radius and window <= 0.1, F' <= −rho cos(window) + O((radius − rho) + rho
// window) < 0 there (the second term is at most the tangent component of d / cos θ_i <= 1 / (eta
// cos θ_c) times those lengths), so a root there is unique. The search (secant from α) is a
// deterministic function of (x, w); the caller re-runs it to decide whether a path found by phase
// sampling could also have been found here (for MIS), so the window and the rare non-converging
// case are part of the technique's definition, not an approximation.
inline bool connect_through_cylinder_side(const Vec3d& x,
                                          double cx,
                                          double cz,
                                          double radius,
                                          const Vec3d& w,
                                          double eta,
                                          double window,
                                          RefractiveConnection* c) {
    const double px = x.x() - cx, pz = x.z() - cz;
    const double alpha = std::atan2(pz, px);
    auto f = [&](double phi, Vec3d* d, double* cos_i, double* s) {
        Vec3d n(std::cos(phi), 0.0, std::sin(phi));
        if (!refract_in(w, n, eta, d, cos_i)) {
            return std::numeric_limits<double>::quiet_NaN();
        }
        *s = (radius - (px * n.x() + pz * n.z())) / *cos_i;
        return (px + *s * d->x()) * -n.z() + (pz + *s * d->z()) * n.x();
    };
    // Secant iteration from φ = α, first step with F' ≈ −rho (exact as x approaches the wall).
    // Deterministic in (x, w), which is all MIS needs (the caller re-runs it); the window
    // check makes a converged root the unique one.
    Vec3d d;
    double cos_i = 0.0, s = 0.0;
    const double rho = std::sqrt(px * px + pz * pz);
    double phi0 = alpha;
    double f0 = f(phi0, &d, &cos_i, &s);
    if (!std::isfinite(f0) || !(rho > 0.0)) {
        return false;
    }
    double phi = alpha + f0 / rho;
    double fp = f0;
    const double tol = 1e-12 * radius;
    for (int it = 0; it < 16; ++it) {
        fp = f(phi, &d, &cos_i, &s);
        if (!std::isfinite(fp) || std::abs(phi - alpha) > window) {
            return false;
        }
        if (std::abs(fp) <= tol || fp == f0) {
            break;
        }
        double next = phi - fp * (phi - phi0) / (fp - f0);
        phi0 = phi;
        f0 = fp;
        phi = next;
    }
    if (!(std::abs(fp) <= 1e-9 * radius)) {
        return false;
    }
    if (!(s > 0.0)) {
        return false;
    }
    c->d = d;
    c->cos_i = cos_i;
    c->s = s;
    c->y = x + s * d;
    c->jacobian = cylinder_side_jacobian(x, cx, cz, radius, d, eta);
    return c->jacobian > 0.0 && std::isfinite(c->jacobian);
}

}  // namespace hdr::render::detail
