// SPDX-License-Identifier: MIT
#pragma once

// Zero-variance-based (Dwivedi) sampling for the exact estimator (RenderParams::guiding,
// path_tracer.cpp). In a half-space of single-scattering albedo α (isotropic scattering) the
// asymptotic importance of a point at depth z falls as e^{−σ_t z / ν0}, ν0 > 1 Case's discrete
// eigenvalue, 1 = (α ν0 / 2) ln((ν0 + 1) / (ν0 − 1)). Sampling the transport kernel times
// that importance gives (Křivánek & d'Eon 2014, "A zero-variance-based sampling scheme for
// Monte Carlo subsurface scattering", SIGGRAPH talk; Dwivedi 1982):
// - the direction with cosine μ0 to the boundary's outward normal from
//   p(μ0) = 1 / ((ν0 − μ0) ln((ν0 + 1) / (ν0 − 1))), azimuth uniform (Meng, Hanika &
//   Dachsbacher 2016, "Improving the Dwivedi sampling scheme", EGSR, eq. 9), drawn as
//   μ0 = ν0 − (ν0 + 1) ((ν0 − 1) / (ν0 + 1))^ξ (their eq. 10);
// - the distance from the stretched exponential σ_t (1 − μ0 / ν0) e^{−σ_t (1 − μ0 / ν0) t}
//   (Křivánek & d'Eon 2014; Meng et al. 2016 eq. 8).
// The path tracer combines a walk of such vertices with the classical walk by one-sample MIS
// over whole paths (PathTracer::init_guiding), so every weight is (true transport) / (mixture
// pdf): exact for any ν0 > 1.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "hdr/core/error.h"
#include "hdr/core/format.h"
#include "hdr/render/renderer.h"
#include "hdr/render/scene.h"

namespace hdr::render::detail {

/// ν0 of an isotropically scattering medium of albedo α in (0, 1): the fit of d'Eon &
/// Křivánek 2020 ("Zero-variance theory for efficient subsurface scattering", SIGGRAPH
/// course, eq. 67), ν0 = 1 / sqrt(1 − α^{2.44294 − 0.0215813 α + 0.578637 / α}) (its limit
/// 1 / sqrt(3 (1 − α)) for α → 1 is diffusion theory's). 1 − α^k is evaluated as
/// −expm1(k ln α), which keeps its digits at α = 0.9999.
inline double dwivedi_nu0(double alpha) {
    alpha = std::clamp(alpha, 1e-6, 1.0 - 1e-12);
    const double k = 2.44294 - 0.0215813 * alpha + 0.578637 / alpha;
    return 1.0 / std::sqrt(-std::expm1(k * std::log(alpha)));
}

/// ln((ν0 + 1) / (ν0 − 1)) for ν0 > 1, as log1p(2 / (ν0 − 1)) (exact digits for large ν0).
inline double dwivedi_log(double nu0) {
    return std::log1p(2.0 / (nu0 - 1.0));
}

/// The Dwivedi pdf over μ0 in [−1, 1] (Meng et al. 2016 eq. 9); `lg` = dwivedi_log(nu0).
inline double dwivedi_pdf(double nu0, double lg, double mu0) {
    return 1.0 / ((nu0 - mu0) * lg);
}

/// Its inverse CDF at ξ in [0, 1) (Meng et al. 2016 eq. 10), clamped to [−1, 1].
inline double dwivedi_sample(double nu0, double lg, double xi) {
    return std::clamp(nu0 - (nu0 + 1.0) * std::exp(-xi * lg), -1.0, 1.0);
}

/// The outward normal of the point of `shape`'s surface nearest to x (inside): the face of a
/// box or slab, a cylinder's cap or side, a sphere's radius. A function of x alone, so that
/// the guided pdf of a direction from x can be evaluated again (MIS with NEE).
inline Eigen::Vector3f nearest_outward_normal(const Shape& shape, const Eigen::Vector3f& x) {
    const Eigen::Vector3f q = x - shape.center;
    auto axis = [&](int a) {
        Eigen::Vector3f n = Eigen::Vector3f::Zero();
        n[a] = q[a] >= 0.0f ? 1.0f : -1.0f;
        return n;
    };
    switch (shape.kind) {
        case ShapeKind::kSphere: {
            const float r = q.norm();
            return r > 0.0f ? Eigen::Vector3f(q / r) : Eigen::Vector3f::UnitY();
        }
        case ShapeKind::kSlab:
            return axis(1);
        case ShapeKind::kBox: {
            const Eigen::Vector3f gap = shape.half_extent - q.cwiseAbs();
            int a = 0;
            gap.minCoeff(&a);
            return axis(a);
        }
        case ShapeKind::kCylinder: {
            const float rxz = std::sqrt(q.x() * q.x() + q.z() * q.z());
            if (shape.half_extent.y() - std::abs(q.y()) <= shape.radius - rxz || !(rxz > 0.0f)) {
                return axis(1);
            }
            return Eigen::Vector3f(q.x() / rxz, 0.0f, q.z() / rxz);
        }
    }
    return Eigen::Vector3f::UnitY();
}

/// kInvalidArgument (at `where`) unless probability is in [0, 1), direction_probability in
/// [0, 1] and ν0 is 0 or > 1 (finite).
inline Result<void> check_guiding(const DwivediGuiding& g, const char* where) {
    if (!(g.direction_probability >= 0.0 && g.direction_probability <= 1.0)) {
        return make_error(ErrorCode::kInvalidArgument,
                          where,
                          "guiding direction probability must lie in [0, 1], got " +
                              format_number(g.direction_probability));
    }
    if (!(g.probability >= 0.0 && g.probability < 1.0)) {
        return make_error(
            ErrorCode::kInvalidArgument,
            where,
            "guiding probability must lie in [0, 1) (0: off), got " + format_number(g.probability));
    }
    if (!(g.nu0 == 0.0 || (g.nu0 > 1.0 && std::isfinite(g.nu0)))) {
        return make_error(ErrorCode::kInvalidArgument,
                          where,
                          "guiding nu0 must be > 1 mean free path (0: from the albedo), got " +
                              format_number(g.nu0));
    }
    return {};
}

}  // namespace hdr::render::detail
