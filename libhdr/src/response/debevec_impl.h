// SPDX-License-Identifier: MIT
#pragma once

// The Ceres cost functions of the Debevec–Malik solver (private; tests run
// ceres::GradientChecker on them). All residuals are linear (or piecewise linear) in the
// unknowns, so the Jacobians are hand-written constants: cheaper than autodiff's Jets for the
// ~10^5 residual blocks of a large problem, and trivially exact.

#include <ceres/sized_cost_function.h>

namespace hdr::response::detail {

/// Data term of D&M eq. (3): r = w · (g(Z_ij) − ln E_i − ln Δt_j). Parameters: g(Z_ij) (1),
/// ln E_i (1). Also the monotonicity tie μ · (g(z) − g(z+1)) (w = μ, ln Δt = 0).
class DataCost final : public ceres::SizedCostFunction<1, 1, 1> {
public:
    DataCost(double weight, double log_dt) : w_(weight), log_dt_(log_dt) {}

    bool Evaluate(double const* const* p, double* r, double** jac) const override {
        r[0] = w_ * (p[0][0] - p[1][0] - log_dt_);
        if (jac) {
            if (jac[0]) {
                jac[0][0] = w_;
            }
            if (jac[1]) {
                jac[1][0] = -w_;
            }
        }
        return true;
    }

private:
    double w_;
    double log_dt_;
};

/// Smoothness term of D&M eq. (3): r = s · (a g(z−1) + b g(z) + c g(z+1)), s = λ w(z), with
/// (a, b, c) = (1, −2, 1) for D&M's g''(z), or the non-uniform second-difference weights of the
/// log-code domain. Parameters: g(z−1), g(z), g(z+1).
class SmoothnessCost final : public ceres::SizedCostFunction<1, 1, 1, 1> {
public:
    SmoothnessCost(double scale, double a, double b, double c)
        : k_{scale * a, scale * b, scale * c} {}

    bool Evaluate(double const* const* p, double* r, double** jac) const override {
        r[0] = k_[0] * p[0][0] + k_[1] * p[1][0] + k_[2] * p[2][0];
        if (jac) {
            for (int k = 0; k < 3; ++k) {
                if (jac[k]) {
                    jac[k][0] = k_[k];
                }
            }
        }
        return true;
    }

private:
    double k_[3];
};

/// Cross-channel shape prior (DebevecParams::cross_channel): r = s · (g_a''(z) − g_b''(z)),
/// s = μ w(z), g''(z) = g(z−1) − 2 g(z) + g(z+1). Parameters: g_a(z−1), g_a(z), g_a(z+1),
/// g_b(z−1), g_b(z), g_b(z+1).
class CrossChannelCost final : public ceres::SizedCostFunction<1, 1, 1, 1, 1, 1, 1> {
public:
    explicit CrossChannelCost(double scale) : s_(scale) {}

    bool Evaluate(double const* const* p, double* r, double** jac) const override {
        const double k[6] = {s_, -2.0 * s_, s_, -s_, 2.0 * s_, -s_};
        r[0] = 0.0;
        for (int i = 0; i < 6; ++i) {
            r[0] += k[i] * p[i][0];
        }
        if (jac) {
            for (int i = 0; i < 6; ++i) {
                if (jac[i]) {
                    jac[i][0] = k[i];
                }
            }
        }
        return true;
    }

private:
    double s_;
};

}  // namespace hdr::response::detail
