// SPDX-License-Identifier: MIT
// The hand-written Jacobians of the Debevec–Malik cost functions, checked against numeric
// differentiation with ceres::GradientChecker (STYLE.md: on every hand-written Jacobian).

#include <vector>

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "response/debevec_impl.h"

namespace hdr::response::detail {
namespace {

bool probe(const ceres::CostFunction& cost, std::vector<double> values, std::string* log) {
    std::vector<const double*> blocks;
    for (double& v : values) {
        blocks.push_back(&v);
    }
    ceres::NumericDiffOptions opts;
    ceres::GradientChecker checker(
        &cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), opts);
    ceres::GradientChecker::ProbeResults results;
    const bool ok = checker.Probe(blocks.data(), 1e-9, &results);
    *log = results.error_log;
    return ok;
}

TEST(DebevecCosts, DataCostResidualAndJacobian) {
    const DataCost cost(12.5, std::log(0.25));
    std::string log;
    EXPECT_TRUE(probe(cost, {-0.7, 0.3}, &log)) << log;
    double g = -0.7;
    double e = 0.3;
    const double* p[2] = {&g, &e};
    double r = 0.0;
    ASSERT_TRUE(cost.Evaluate(p, &r, nullptr));
    EXPECT_DOUBLE_EQ(r, 12.5 * (-0.7 - 0.3 - std::log(0.25)));
}

TEST(DebevecCosts, SmoothnessCostResidualAndJacobian) {
    const SmoothnessCost d2(30.0 * 64.0, 1.0, -2.0, 1.0);
    std::string log;
    EXPECT_TRUE(probe(d2, {-1.2, -1.0, -0.9}, &log)) << log;
    double a = -1.2;
    double b = -1.0;
    double c = -0.9;
    const double* p[3] = {&a, &b, &c};
    double r = 0.0;
    ASSERT_TRUE(d2.Evaluate(p, &r, nullptr));
    EXPECT_NEAR(r, 30.0 * 64.0 * (-1.2 + 2.0 - 0.9), 1e-12);
}

TEST(DebevecCosts, CrossChannelCostResidualAndJacobian) {
    const CrossChannelCost cost(30.0 * 64.0);
    std::string log;
    EXPECT_TRUE(probe(cost, {-1.2, -1.0, -0.9, -1.5, -1.1, -0.8}, &log)) << log;
    double v[6] = {-1.2, -1.0, -0.9, -1.5, -1.1, -0.8};
    const double* p[6] = {&v[0], &v[1], &v[2], &v[3], &v[4], &v[5]};
    double r = 0.0;
    ASSERT_TRUE(cost.Evaluate(p, &r, nullptr));
    EXPECT_NEAR(r, 30.0 * 64.0 * ((-1.2 + 2.0 - 0.9) - (-1.5 + 2.2 - 0.8)), 1e-12);
}

}  // namespace
}  // namespace hdr::response::detail
