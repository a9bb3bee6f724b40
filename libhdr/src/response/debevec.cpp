// SPDX-License-Identifier: MIT
#include "hdr/response/debevec.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <sstream>

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>

#include "core/parallel_impl.h"
#include "debevec_impl.h"

namespace hdr::response {
namespace {

const char* kChannelNames[3] = {"R", "G", "B"};

Result<void> check_inputs(std::span<const CodeImage> frames,
                          std::span<const double> exposure_values) {
    if (frames.size() < 2) {
        return make_error(
            ErrorCode::kInvalidData,
            "",
            "response recovery needs at least 2 exposures, got " + std::to_string(frames.size()));
    }
    if (exposure_values.size() != frames.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "got " + std::to_string(exposure_values.size()) +
                              " exposure values for " + std::to_string(frames.size()) + " frames");
    }
    bool all_equal = true;
    for (size_t j = 0; j < exposure_values.size(); ++j) {
        const double v = exposure_values[j];
        if (!std::isfinite(v) || v <= 0.0) {
            std::ostringstream s;
            s << "exposure value " << v << " is not finite and positive";
            return make_error(ErrorCode::kInvalidData, "frame " + std::to_string(j), s.str());
        }
        all_equal = all_equal && v == exposure_values[0];
    }
    if (all_equal) {
        std::ostringstream s;
        s << "all " << frames.size() << " exposure values are equal (" << exposure_values[0]
          << "): the stack says nothing about the response";
        return make_error(ErrorCode::kInvalidData, "", s.str());
    }
    const CodeImage& f0 = frames[0];
    auto describe = [](const CodeImage& f) {
        return std::to_string(f.width) + "x" + std::to_string(f.height) + "x" +
               std::to_string(f.channels) + " " + std::to_string(f.bits) + "-bit";
    };
    if (f0.width <= 0 || f0.height <= 0) {
        return make_error(ErrorCode::kInvalidData, "frame 0", "empty image");
    }
    if (f0.channels != 1 && f0.channels != 3) {
        return make_error(ErrorCode::kInvalidData,
                          "frame 0",
                          std::to_string(f0.channels) + " channels; expected 1 or 3");
    }
    if (f0.bits != 8 && f0.bits != 16) {
        return make_error(ErrorCode::kInvalidData,
                          "frame 0",
                          std::to_string(f0.bits) + " bits per code value; expected 8 or 16");
    }
    for (size_t j = 0; j < frames.size(); ++j) {
        const CodeImage& f = frames[j];
        const std::string where = "frame " + std::to_string(j);
        if (f.width != f0.width || f.height != f0.height || f.channels != f0.channels ||
            f.bits != f0.bits) {
            return make_error(ErrorCode::kInvalidData,
                              where,
                              "is " + describe(f) + " but frame 0 is " + describe(f0));
        }
        if (f.data.size() != f.pixel_count() * static_cast<size_t>(f.channels)) {
            return make_error(ErrorCode::kInvalidData,
                              where,
                              "holds " + std::to_string(f.data.size()) + " values, expected " +
                                  std::to_string(f.pixel_count() * f.channels));
        }
        const int zmax = f.levels() - 1;
        bool all_black = true;
        bool all_clipped = true;
        for (uint16_t z : f.data) {
            if (z > zmax) {
                return make_error(ErrorCode::kInvalidData,
                                  where,
                                  "code value " + std::to_string(z) + " exceeds the " +
                                      std::to_string(f.bits) + "-bit maximum " +
                                      std::to_string(zmax));
            }
            all_black = all_black && z == 0;
            all_clipped = all_clipped && z == zmax;
        }
        if (all_black) {
            return make_error(
                ErrorCode::kInvalidData, where, "is entirely black (every code is 0)");
        }
        if (all_clipped) {
            return make_error(ErrorCode::kInvalidData,
                              where,
                              "is entirely clipped (every code is " + std::to_string(zmax) + ")");
        }
    }
    return {};
}

// One channel's least-squares problem: observed levels of the samples, and its solution.
struct ChannelProblem {
    int levels = 0;               // L, unknown g levels
    int frames = 0;               // P
    std::vector<int> level;       // N × P observed levels (after 16-bit binning)
    std::vector<uint8_t> used;    // sample has >= 2 equations of non-zero weight
    std::vector<double> weights;  // w(0..L−1)
    std::vector<double> log_dt;   // ln Δt_j
    // Solution.
    std::vector<double> g;
    std::vector<double> log_e;
};

struct StageSummary {
    bool converged = false;
    bool usable = false;
    int iterations = 0;
    double initial_cost = 0.0;
    double final_cost = 0.0;
    std::string message;
};

// Builds and solves the problem of D&M eq. (3) for one channel, starting from (g, log_e).
// `robust` adds the optional loss; `ties` are the pairs (z, z+1) held equal (monotonicity).
StageSummary run_stage(ChannelProblem& cp,
                       const DebevecParams& params,
                       bool robust,
                       const std::vector<int>& ties) {
    const bool linear = !robust;
    const int L = cp.levels;
    const int P = cp.frames;
    const size_t N = cp.used.size();

    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.enable_fast_removal = false;
    po.disable_all_safety_checks = true;  // the blocks are built here, valid by construction
    ceres::Problem problem(po);

    // One cost function per (level, frame) pair and one loss per level, shared by all
    // residual blocks that need it (a few hundred objects instead of one per equation).
    std::vector<std::unique_ptr<detail::DataCost>> data(static_cast<size_t>(L) * P);
    std::unique_ptr<ceres::LossFunction> rho;
    if (robust) {
        if (params.loss == RobustLoss::kHuber) {
            rho = std::make_unique<ceres::HuberLoss>(params.loss_scale);
        } else {
            rho = std::make_unique<ceres::CauchyLoss>(params.loss_scale);
        }
    }
    // With a loss, the data residual is the unweighted e and the weight moves into the loss:
    // cost w² ρ(e²), so that ρ's scale is in ln-exposure units whatever w is.
    std::vector<std::unique_ptr<ceres::LossFunction>> scaled(static_cast<size_t>(L));
    for (size_t i = 0; i < N; ++i) {
        if (!cp.used[i]) {
            continue;
        }
        for (int j = 0; j < P; ++j) {
            const int l = cp.level[i * P + j];
            const double w = cp.weights[static_cast<size_t>(l)];
            if (w <= 0.0) {
                continue;
            }
            auto& cost = data[static_cast<size_t>(l) * P + j];
            if (!cost) {
                cost = std::make_unique<detail::DataCost>(robust ? 1.0 : w,
                                                          cp.log_dt[static_cast<size_t>(j)]);
            }
            ceres::LossFunction* loss = nullptr;
            if (robust) {
                auto& s = scaled[static_cast<size_t>(l)];
                if (!s) {
                    s = std::make_unique<ceres::ScaledLoss>(
                        rho.get(), w * w, ceres::DO_NOT_TAKE_OWNERSHIP);
                }
                loss = s.get();
            }
            problem.AddResidualBlock(cost.get(), loss, &cp.g[static_cast<size_t>(l)], &cp.log_e[i]);
        }
    }
    // Smoothness, D&M eq. (3) second sum: λ w(z) g''(z) for z = 1 .. L−2.
    std::vector<std::unique_ptr<detail::SmoothnessCost>> smooth(static_cast<size_t>(L));
    for (int z = 1; z + 1 < L; ++z) {
        const double s = params.lambda * cp.weights[static_cast<size_t>(z)];
        if (s <= 0.0) {
            continue;
        }
        smooth[static_cast<size_t>(z)] =
            std::make_unique<detail::SmoothnessCost>(s, 1.0, -2.0, 1.0);
        problem.AddResidualBlock(smooth[static_cast<size_t>(z)].get(),
                                 nullptr,
                                 &cp.g[static_cast<size_t>(z - 1)],
                                 &cp.g[static_cast<size_t>(z)],
                                 &cp.g[static_cast<size_t>(z + 1)]);
    }
    // Monotonicity, active set: each tied pair (z, z+1) gets the stiff linear residual
    // μ (g(z) − g(z+1)), μ = 10^3 × the largest data weight, which makes the pair equal to
    // ~1e-6 (a tie costs (10^3 w_max δ)², far more than any data term can gain). See
    // solve_channel for how pairs enter the set.
    std::unique_ptr<detail::DataCost> tie;
    if (!ties.empty()) {
        const double wmax = *std::max_element(cp.weights.begin(), cp.weights.end());
        tie = std::make_unique<detail::DataCost>(1e3 * wmax, 0.0);
        for (int z : ties) {
            double* a = &cp.g[static_cast<size_t>(z)];
            double* b = &cp.g[static_cast<size_t>(z + 1)];
            if (problem.HasParameterBlock(a) && problem.HasParameterBlock(b)) {
                problem.AddResidualBlock(tie.get(), nullptr, a, b);
            }
        }
    }
    // The anchor g(z_mid) = 0 (D&M's gsolve.m adds it as one heavily weighted equation; we hold
    // the unknown constant, which is exact and removes the null space).
    double* anchor = &cp.g[static_cast<size_t>(L / 2)];
    if (problem.HasParameterBlock(anchor)) {
        problem.SetParameterBlockConstant(anchor);
    }

    // Schur ordering: the ln E_i (each in P equations only) are eliminated first, leaving the
    // L × L reduced system in g.
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (size_t i = 0; i < N; ++i) {
        if (cp.used[i] && problem.HasParameterBlock(&cp.log_e[i])) {
            ordering->AddElementToGroup(&cp.log_e[i], 0);
        }
    }
    for (int z = 0; z < L; ++z) {
        if (problem.HasParameterBlock(&cp.g[static_cast<size_t>(z)])) {
            ordering->AddElementToGroup(&cp.g[static_cast<size_t>(z)], 1);
        }
    }

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_SCHUR;
    options.linear_solver_ordering = ordering;
    options.num_threads = 1;  // parallelism is over channels (deterministic results)
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    options.max_num_iterations = params.max_iterations;
    options.function_tolerance = 1e-10;
    options.gradient_tolerance = 1e-12;
    options.parameter_tolerance = 1e-10;
    if (linear) {
        // The plain problem is linear least squares: a huge trust region makes the first
        // Levenberg–Marquardt step the Gauss–Newton step, i.e. the exact solution.
        options.initial_trust_region_radius = 1e12;
        options.max_trust_region_radius = 1e16;
    }

    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);

    StageSummary out;
    out.converged = summary.termination_type == ceres::CONVERGENCE;
    out.usable = summary.IsSolutionUsable();
    out.iterations = static_cast<int>(summary.iterations.size());
    out.initial_cost = summary.initial_cost;
    out.final_cost = summary.final_cost;
    out.message = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ", " +
                  summary.message;
    return out;
}

struct ChannelOutcome {
    bool ok = false;
    Error error;
    StageSummary first;
    StageSummary last;
    int iterations = 0;
    bool converged = false;
    double rms = 0.0;
    size_t equations = 0;
    double max_violation = 0.0;
    int rounds = 0;
};

ChannelOutcome solve_channel(ChannelProblem& cp, const DebevecParams& params) {
    ChannelOutcome out;
    const int L = cp.levels;
    const int P = cp.frames;
    const size_t N = cp.used.size();
    const int mid = L / 2;

    // Initial guess: a linear camera, g0(z) = ln((z + ½) / L) shifted to g0(mid) = 0, and
    // ln E_i as the weighted mean of g0(Z_ij) − ln Δt_j.
    cp.g.resize(static_cast<size_t>(L));
    for (int z = 0; z < L; ++z) {
        cp.g[static_cast<size_t>(z)] = std::log((z + 0.5) / (mid + 0.5));
    }
    cp.log_e.assign(N, 0.0);
    for (size_t i = 0; i < N; ++i) {
        double sw = 0.0;
        double s = 0.0;
        for (int j = 0; j < P; ++j) {
            const int l = cp.level[i * P + j];
            const double w = cp.weights[static_cast<size_t>(l)];
            sw += w;
            s += w * (cp.g[static_cast<size_t>(l)] - cp.log_dt[static_cast<size_t>(j)]);
        }
        cp.log_e[i] = sw > 0.0 ? s / sw : 0.0;
    }

    const bool robust = params.loss != RobustLoss::kNone;
    const std::vector<int> no_ties;
    out.first = run_stage(cp, params, false, no_ties);
    out.last = out.first;
    out.iterations = out.first.iterations;
    out.converged = out.first.converged;
    // Second stage, from the linear solution: the robust loss (non-convex for Cauchy, hence
    // the good starting point).
    if (out.first.usable && robust) {
        out.last = run_stage(cp, params, true, no_ties);
        out.iterations += out.last.iterations;
        out.converged = out.converged && out.last.converged;
    }
    // Monotonicity g(z) <= g(z+1) by a primal active set: tie every decreasing pair, re-solve
    // from the current solution, and repeat while new decreases appear (ties are never
    // released, so at most L rounds; in practice 1-4). Each round is one linear solve (or a
    // robust one), far cheaper than a hinge penalty, which took ~40 Levenberg–Marquardt
    // iterations, or a reparameterisation of g as a cumulative sum of non-negative increments
    // (exact with Ceres bounds, but every data term would depend on up to L/2 increments: a
    // dense Jacobian). Keeping ties that the exact optimum might release makes the result a
    // slight over-flattening of the constrained optimum, only where the free fit decreased.
    std::vector<int> ties;
    std::vector<uint8_t> tied(static_cast<size_t>(L), 0);
    while (params.monotonic && out.last.usable && out.rounds < L) {
        bool added = false;
        for (int z = 0; z + 1 < L; ++z) {
            if (!tied[static_cast<size_t>(z)] &&
                cp.g[static_cast<size_t>(z)] > cp.g[static_cast<size_t>(z + 1)] + 1e-9) {
                tied[static_cast<size_t>(z)] = 1;
                ties.push_back(z);
                added = true;
            }
        }
        if (!added) {
            break;
        }
        out.last = run_stage(cp, params, robust, ties);
        out.iterations += out.last.iterations;
        out.converged = out.converged && out.last.converged;
        ++out.rounds;
    }
    if (!out.last.usable) {
        out.error = make_error(ErrorCode::kInternal, "", "Ceres failed: " + out.last.message);
        return out;
    }
    for (double v : cp.g) {
        if (!std::isfinite(v)) {
            out.error =
                make_error(ErrorCode::kNotConverged,
                           "",
                           "the solver produced a non-finite response (" + out.last.message + ")");
            return out;
        }
    }
    if (params.monotonic) {
        for (int z = 0; z + 1 < L; ++z) {
            out.max_violation = std::max(
                out.max_violation, cp.g[static_cast<size_t>(z)] - cp.g[static_cast<size_t>(z + 1)]);
        }
        // Remove the ties' residual differences (~1e-6) outward from the anchor, which stays.
        for (int z = mid + 1; z < L; ++z) {
            cp.g[static_cast<size_t>(z)] =
                std::max(cp.g[static_cast<size_t>(z)], cp.g[static_cast<size_t>(z - 1)]);
        }
        for (int z = mid - 1; z >= 0; --z) {
            cp.g[static_cast<size_t>(z)] =
                std::min(cp.g[static_cast<size_t>(z)], cp.g[static_cast<size_t>(z + 1)]);
        }
    }
    double sse = 0.0;
    for (size_t i = 0; i < N; ++i) {
        if (!cp.used[i]) {
            continue;
        }
        for (int j = 0; j < P; ++j) {
            const int l = cp.level[i * P + j];
            if (cp.weights[static_cast<size_t>(l)] <= 0.0) {
                continue;
            }
            const double e =
                cp.g[static_cast<size_t>(l)] - cp.log_e[i] - cp.log_dt[static_cast<size_t>(j)];
            sse += e * e;
            ++out.equations;
        }
    }
    out.rms = out.equations > 0 ? std::sqrt(sse / static_cast<double>(out.equations)) : 0.0;
    out.ok = true;
    return out;
}

// Linear interpolation of bin values (bin b centred on code (b + ½)·size − ½) to every code,
// extrapolating the end bins' slopes, then re-anchored at code levels/2.
std::vector<double> expand_bins(const std::vector<double>& bins, int codes) {
    const int L = static_cast<int>(bins.size());
    const double size = static_cast<double>(codes) / L;
    std::vector<double> out(static_cast<size_t>(codes));
    for (int z = 0; z < codes; ++z) {
        const double t = (z + 0.5) / size - 0.5;
        const int b0 = std::clamp(static_cast<int>(std::floor(t)), 0, L - 2);
        const double f = t - b0;
        out[static_cast<size_t>(z)] =
            (1.0 - f) * bins[static_cast<size_t>(b0)] + f * bins[static_cast<size_t>(b0 + 1)];
    }
    const double shift = out[static_cast<size_t>(codes / 2)];
    for (double& v : out) {
        v -= shift;
    }
    return out;
}

}  // namespace

Result<RobustLoss> parse_robust_loss(const std::string& name) {
    if (name == "none") {
        return RobustLoss::kNone;
    }
    if (name == "huber") {
        return RobustLoss::kHuber;
    }
    if (name == "cauchy") {
        return RobustLoss::kCauchy;
    }
    return make_error(ErrorCode::kInvalidArgument,
                      "",
                      "unknown robust loss '" + name + "' (valid: none, huber, cauchy)");
}

const char* to_string(RobustLoss loss) {
    switch (loss) {
        case RobustLoss::kNone:
            return "none";
        case RobustLoss::kHuber:
            return "huber";
        case RobustLoss::kCauchy:
            return "cauchy";
    }
    return "?";
}

Result<void> DebevecParams::validate() const {
    if (!std::isfinite(lambda) || lambda < 0.0) {
        std::ostringstream s;
        s << "smoothness lambda must be finite and >= 0, got " << lambda;
        return make_error(ErrorCode::kInvalidArgument, "", s.str());
    }
    if (loss != RobustLoss::kNone && !(std::isfinite(loss_scale) && loss_scale > 0.0)) {
        std::ostringstream s;
        s << "robust loss scale must be finite and > 0, got " << loss_scale;
        return make_error(ErrorCode::kInvalidArgument, "", s.str());
    }
    if (levels_16bit < 16 || levels_16bit > 65536 || (levels_16bit & (levels_16bit - 1)) != 0) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "levels_16bit must be a power of two in [16, 65536], got " +
                              std::to_string(levels_16bit));
    }
    if (max_iterations < 1) {
        return make_error(ErrorCode::kInvalidArgument, "", "max_iterations must be >= 1");
    }
    if (threads < 0) {
        return make_error(ErrorCode::kInvalidArgument, "", "threads must be >= 0");
    }
    return samples.validate();
}

std::string ResponseReport::to_string() const {
    std::ostringstream s;
    s << (converged ? "converged" : "NOT converged") << " in " << iterations << " iterations, cost "
      << initial_cost << " -> " << final_cost << ", " << samples_used << " samples, " << equations
      << " equations, " << levels_solved << " levels, rms residual (R G B) " << rms_residual[0]
      << " " << rms_residual[1] << " " << rms_residual[2] << ", " << seconds << " s; " << message;
    return s.str();
}

Result<DebevecResult> recover_response_debevec(std::span<const CodeImage> frames,
                                               std::span<const double> exposure_values,
                                               const DebevecParams& params,
                                               const ProgressFn& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(check_inputs(frames, exposure_values));

    const CodeImage& f0 = frames[0];
    const int codes = f0.levels();
    DebevecResult result;
    if (f0.bits == 16 && params.sixteen_bit == SixteenBitMode::kLinear) {
        result.curve = ResponseCurve::linear(codes);
        result.report.converged = true;
        result.report.message = "16-bit input taken as linear (no solve)";
        result.report.levels_solved = 0;
        return result;
    }
    const int L = f0.bits == 16 ? params.levels_16bit : codes;
    int shift = 0;
    while ((codes >> shift) > L) {
        ++shift;
    }

    std::vector<SamplePixel> samples =
        select_samples(frames, exposure_values, params.samples, &result.report.selection);
    if (samples.empty()) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          "no usable sample pixels: every pixel is clipped (code 0 or " +
                              std::to_string(codes - 1) + ") in some channel of every frame");
    }

    const int P = static_cast<int>(frames.size());
    const size_t N = samples.size();
    const int nch = f0.channels;
    std::vector<ChannelProblem> problems(static_cast<size_t>(nch));
    for (int c = 0; c < nch; ++c) {
        ChannelProblem& cp = problems[static_cast<size_t>(c)];
        cp.levels = L;
        cp.frames = P;
        cp.weights = weight_table(params.weighting, L);
        for (double v : exposure_values) {
            cp.log_dt.push_back(std::log(v));
        }
        cp.level.resize(N * static_cast<size_t>(P));
        cp.used.assign(N, 0);
        for (size_t i = 0; i < N; ++i) {
            int eqs = 0;
            for (int j = 0; j < P; ++j) {
                const int l =
                    frames[static_cast<size_t>(j)].at(samples[i].x, samples[i].y, c) >> shift;
                cp.level[i * P + j] = l;
                eqs += cp.weights[static_cast<size_t>(l)] > 0.0 ? 1 : 0;
            }
            cp.used[i] = eqs >= 2 ? 1 : 0;
        }
        if (std::count(cp.used.begin(), cp.used.end(), uint8_t{1}) == 0) {
            return make_error(ErrorCode::kInvalidData,
                              "",
                              std::string("channel ") + (nch == 1 ? "grey" : kChannelNames[c]) +
                                  ": no sample pixel is unclipped in two or more frames");
        }
    }

    std::vector<ChannelOutcome> outcomes(static_cast<size_t>(nch));
    std::mutex progress_mutex;
    int done = 0;
    try {
        hdr::detail::run_in_arena(params.threads, [&] {
            tbb::parallel_for(0, nch, [&](int c) {
                outcomes[static_cast<size_t>(c)] =
                    solve_channel(problems[static_cast<size_t>(c)], params);
                if (progress) {
                    std::lock_guard<std::mutex> lock(progress_mutex);
                    progress(static_cast<double>(++done) / nch);
                }
            });
        });
    } catch (const std::exception& e) {
        return make_error(
            ErrorCode::kInternal, "", std::string("response solver failed: ") + e.what());
    }

    ResponseReport& rep = result.report;
    rep.converged = true;
    rep.samples_used = N;
    rep.levels_solved = L;
    result.curve.levels = codes;
    for (int c = 0; c < nch; ++c) {
        const ChannelOutcome& o = outcomes[static_cast<size_t>(c)];
        const std::string name = nch == 1 ? "grey" : kChannelNames[c];
        if (!o.ok) {
            return o.error.with_context("channel " + name);
        }
        rep.converged = rep.converged && o.converged;
        rep.iterations = std::max(rep.iterations, o.iterations);
        rep.initial_cost += o.first.initial_cost;
        rep.final_cost += o.last.final_cost;
        rep.equations += o.equations;
        rep.max_monotonic_violation = std::max(rep.max_monotonic_violation, o.max_violation);
        rep.monotonic_rounds = std::max(rep.monotonic_rounds, o.rounds);
        if (!rep.message.empty()) {
            rep.message += "; ";
        }
        rep.message += name + ": " + o.last.message;
        const std::vector<double>& g = problems[static_cast<size_t>(c)].g;
        std::vector<double> full = L == codes ? g : expand_bins(g, codes);
        if (nch == 1) {
            rep.rms_residual[0] = rep.rms_residual[1] = rep.rms_residual[2] = o.rms;
            result.curve.g = {full, full, full};
        } else {
            rep.rms_residual[c] = o.rms;
            result.curve.g[static_cast<size_t>(c)] = std::move(full);
        }
    }
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace hdr::response
