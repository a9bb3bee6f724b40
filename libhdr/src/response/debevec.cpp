// SPDX-License-Identifier: MIT
#include "hdr/response/debevec.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <utility>

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>

#include "core/parallel_impl.h"
#include "debevec_impl.h"

namespace hdr::response {
namespace {

const char* kChannelNames[3] = {"R", "G", "B"};

std::string channel_name(int c, int channels) {
    return channels == 1 ? "grey" : kChannelNames[c];
}

// ---- Input checks -------------------------------------------------------------------------

// At least two frames, one exposure value per frame, each finite and positive, not all equal.
Result<void> check_exposures(size_t frame_count, std::span<const double> exposure_values) {
    if (frame_count < 2) {
        return make_error(
            ErrorCode::kInvalidData,
            "",
            "response recovery needs at least 2 exposures, got " + std::to_string(frame_count));
    }
    if (exposure_values.size() != frame_count) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "got " + std::to_string(exposure_values.size()) +
                              " exposure values for " + std::to_string(frame_count) + " frames");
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
        s << "all " << frame_count << " exposure values are equal (" << exposure_values[0]
          << "): the stack says nothing about the response";
        return make_error(ErrorCode::kInvalidData, "", s.str());
    }
    return {};
}

/// The smallest and largest of `n` codes, in branch-free (vectorised) blocks. When no code of
/// type T can exceed `zmax` (bytes, or 16-bit codes of a 16-bit frame) only "all black" and
/// "all clipped" remain to be found, so the scan stops at the first block after which some
/// code is above 0 and some below zmax: the range then fails neither test, as the whole
/// frame's would not (issue #17: a full pass over every frame, on one thread, was part of
/// calibration's wall time).
template <typename T>
std::pair<uint16_t, uint16_t> code_range(const T* codes, size_t n, int zmax) {
    constexpr size_t kBlock = size_t{1} << 16;
    const bool can_stop = zmax >= std::numeric_limits<T>::max();
    T lo = std::numeric_limits<T>::max();
    T hi = 0;
    for (size_t b = 0; b < n; b += kBlock) {
        const size_t e = std::min(n, b + kBlock);
        for (size_t i = b; i < e; ++i) {
            lo = std::min(lo, codes[i]);
            hi = std::max(hi, codes[i]);
        }
        if (can_stop && hi > 0 && lo < zmax) {
            break;
        }
    }
    return {lo, hi};
}

std::string describe(const CodeView& f) {
    return std::to_string(f.width) + "x" + std::to_string(f.height) + "x" +
           std::to_string(f.channels) + " " + std::to_string(f.bits) + "-bit";
}

// Frame 0 sets the shape every frame must have: non-empty, 1 or 3 channels, 8 or 16 bits.
Result<void> check_first_frame(const CodeView& f0) {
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
    return {};
}

// Frame j: frame 0's shape, one code per sample, codes within the bit depth, and neither
// entirely black nor entirely clipped (such a frame carries no equation of D&M eq. 3).
Result<void> check_frame(const CodeView& f, const CodeView& f0, size_t j) {
    const std::string where = "frame " + std::to_string(j);
    if (f.width != f0.width || f.height != f0.height || f.channels != f0.channels ||
        f.bits != f0.bits) {
        return make_error(ErrorCode::kInvalidData,
                          where,
                          "is " + describe(f) + " but frame 0 is " + describe(f0));
    }
    const size_t values = f.codes8 || f.codes16 ? f.size : 0;
    if (values != f.pixel_count() * static_cast<size_t>(f.channels)) {
        return make_error(ErrorCode::kInvalidData,
                          where,
                          "holds " + std::to_string(values) + " values, expected " +
                              std::to_string(f.pixel_count() * f.channels));
    }
    const int zmax = f.levels() - 1;
    // The smallest and largest code (code_range); the first code beyond the maximum is
    // looked for only when there is one.
    const auto [lo, hi] =
        f.codes8 ? code_range(f.codes8, values, zmax) : code_range(f.codes16, values, zmax);
    if (hi > zmax) {
        uint16_t z = 0;
        for (size_t i = 0; i < values && z <= zmax; ++i) {
            z = f.codes8 ? f.codes8[i] : f.codes16[i];
        }
        return make_error(ErrorCode::kInvalidData,
                          where,
                          "code value " + std::to_string(z) + " exceeds the " +
                              std::to_string(f.bits) + "-bit maximum " + std::to_string(zmax));
    }
    const bool all_black = hi == 0;
    const bool all_clipped = lo == zmax;
    if (all_black) {
        return make_error(ErrorCode::kInvalidData, where, "is entirely black (every code is 0)");
    }
    if (all_clipped) {
        return make_error(ErrorCode::kInvalidData,
                          where,
                          "is entirely clipped (every code is " + std::to_string(zmax) + ")");
    }
    return {};
}

Result<void> check_inputs(std::span<const CodeView> frames,
                          std::span<const double> exposure_values) {
    HDR_RETURN_IF_ERROR(check_exposures(frames.size(), exposure_values));
    HDR_RETURN_IF_ERROR(check_first_frame(frames[0]));
    for (size_t j = 0; j < frames.size(); ++j) {
        HDR_RETURN_IF_ERROR(check_frame(frames[j], frames[0], j));
    }
    return {};
}

// ---- One channel's least-squares problem --------------------------------------------------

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

// Channel c's observations Z_ij of the samples, binned by `shift` bits to L levels.
// kInvalidData if no sample has two equations of non-zero weight.
Result<ChannelProblem> make_channel_problem(std::span<const CodeView> frames,
                                            std::span<const double> exposure_values,
                                            const std::vector<SamplePixel>& samples,
                                            Weighting weighting,
                                            int c,
                                            int L,
                                            int shift) {
    const int P = static_cast<int>(frames.size());
    const size_t N = samples.size();
    ChannelProblem cp;
    cp.levels = L;
    cp.frames = P;
    cp.weights = weight_table(weighting, L);
    for (double v : exposure_values) {
        cp.log_dt.push_back(std::log(v));
    }
    cp.level.resize(N * static_cast<size_t>(P));
    cp.used.assign(N, 0);
    for (size_t i = 0; i < N; ++i) {
        int eqs = 0;
        for (int j = 0; j < P; ++j) {
            const int l = frames[static_cast<size_t>(j)].at(samples[i].x, samples[i].y, c) >> shift;
            cp.level[i * P + j] = l;
            eqs += cp.weights[static_cast<size_t>(l)] > 0.0 ? 1 : 0;
        }
        cp.used[i] = eqs >= 2 ? 1 : 0;
    }
    if (std::count(cp.used.begin(), cp.used.end(), uint8_t{1}) == 0) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          "channel " + channel_name(c, frames[0].channels) +
                              ": no sample pixel is unclipped in two or more frames");
    }
    return cp;
}

// ---- One Ceres solve of D&M eq. (3) ---------------------------------------------------------

struct StageSummary {
    bool converged = false;
    bool usable = false;
    int iterations = 0;
    double initial_cost = 0.0;
    double final_cost = 0.0;
    std::string message;
};

// The cost and loss objects of one stage. Each is shared by all the residual blocks that need
// it (a few hundred objects instead of one per equation) and owned here, not by the problem.
struct StageTerms {
    std::vector<std::unique_ptr<detail::DataCost>> data;          // per (level, frame)
    std::unique_ptr<ceres::LossFunction> rho;                     // the robust loss, if any
    std::vector<std::unique_ptr<ceres::LossFunction>> scaled;     // per level: w² ρ
    std::vector<std::unique_ptr<detail::SmoothnessCost>> smooth;  // per level
    std::unique_ptr<detail::DataCost> tie;                        // monotonicity ties
};

ceres::Problem::Options problem_options() {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.enable_fast_removal = false;
    po.disable_all_safety_checks = true;  // the blocks are built here, valid by construction
    return po;
}

std::unique_ptr<ceres::LossFunction> make_loss(const DebevecParams& params) {
    if (params.loss == RobustLoss::kHuber) {
        return std::make_unique<ceres::HuberLoss>(params.loss_scale);
    }
    return std::make_unique<ceres::CauchyLoss>(params.loss_scale);
}

// Data terms, D&M eq. (3) first sum: w(Z_ij) (g(Z_ij) − ln E_i − ln Δt_j) for every used
// sample i and frame j of non-zero weight. With a loss, the data residual is the unweighted e
// and the weight moves into the loss: cost w² ρ(e²), so that ρ's scale is in ln-exposure
// units whatever w is.
void add_data_terms(ceres::Problem& problem,
                    ChannelProblem& cp,
                    const DebevecParams& params,
                    bool robust,
                    StageTerms& terms) {
    const int L = cp.levels;
    const int P = cp.frames;
    const size_t N = cp.used.size();
    terms.data.resize(static_cast<size_t>(L) * P);
    if (robust) {
        terms.rho = make_loss(params);
    }
    terms.scaled.resize(static_cast<size_t>(L));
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
            auto& cost = terms.data[static_cast<size_t>(l) * P + j];
            if (!cost) {
                cost = std::make_unique<detail::DataCost>(robust ? 1.0 : w,
                                                          cp.log_dt[static_cast<size_t>(j)]);
            }
            ceres::LossFunction* loss = nullptr;
            if (robust) {
                auto& s = terms.scaled[static_cast<size_t>(l)];
                if (!s) {
                    s = std::make_unique<ceres::ScaledLoss>(
                        terms.rho.get(), w * w, ceres::DO_NOT_TAKE_OWNERSHIP);
                }
                loss = s.get();
            }
            problem.AddResidualBlock(cost.get(), loss, &cp.g[static_cast<size_t>(l)], &cp.log_e[i]);
        }
    }
}

// Smoothness, D&M eq. (3) second sum: λ w(z) g''(z) for z = 1 .. L−2.
void add_smoothness_terms(ceres::Problem& problem,
                          ChannelProblem& cp,
                          const DebevecParams& params,
                          StageTerms& terms) {
    const int L = cp.levels;
    terms.smooth.resize(static_cast<size_t>(L));
    for (int z = 1; z + 1 < L; ++z) {
        const double s = params.lambda * cp.weights[static_cast<size_t>(z)];
        if (s <= 0.0) {
            continue;
        }
        terms.smooth[static_cast<size_t>(z)] =
            std::make_unique<detail::SmoothnessCost>(s, 1.0, -2.0, 1.0);
        problem.AddResidualBlock(terms.smooth[static_cast<size_t>(z)].get(),
                                 nullptr,
                                 &cp.g[static_cast<size_t>(z - 1)],
                                 &cp.g[static_cast<size_t>(z)],
                                 &cp.g[static_cast<size_t>(z + 1)]);
    }
}

// Monotonicity, active set: each tied pair (z, z+1) gets the stiff linear residual
// μ (g(z) − g(z+1)), μ = 10^3 × the largest data weight, which makes the pair equal to
// ~1e-6 (a tie costs (10^3 w_max δ)², far more than any data term can gain). See
// solve_monotonic for how pairs enter the set.
void add_ties(ceres::Problem& problem,
              ChannelProblem& cp,
              const std::vector<int>& ties,
              StageTerms& terms) {
    if (ties.empty()) {
        return;
    }
    const double wmax = *std::max_element(cp.weights.begin(), cp.weights.end());
    terms.tie = std::make_unique<detail::DataCost>(1e3 * wmax, 0.0);
    for (int z : ties) {
        double* a = &cp.g[static_cast<size_t>(z)];
        double* b = &cp.g[static_cast<size_t>(z + 1)];
        if (problem.HasParameterBlock(a) && problem.HasParameterBlock(b)) {
            problem.AddResidualBlock(terms.tie.get(), nullptr, a, b);
        }
    }
}

// The anchor g(z_mid) = 0 (D&M's gsolve.m adds it as one heavily weighted equation; we hold
// the unknown constant, which is exact and removes the null space).
void hold_anchor(ceres::Problem& problem, ChannelProblem& cp) {
    double* anchor = &cp.g[static_cast<size_t>(cp.levels / 2)];
    if (problem.HasParameterBlock(anchor)) {
        problem.SetParameterBlockConstant(anchor);
    }
}

// Schur ordering: the ln E_i (each in P equations only) are eliminated first, leaving the
// L × L reduced system in g.
void add_to_ordering(const ceres::Problem& problem,
                     ChannelProblem& cp,
                     ceres::ParameterBlockOrdering& ordering) {
    for (size_t i = 0; i < cp.used.size(); ++i) {
        if (cp.used[i] && problem.HasParameterBlock(&cp.log_e[i])) {
            ordering.AddElementToGroup(&cp.log_e[i], 0);
        }
    }
    for (int z = 0; z < cp.levels; ++z) {
        if (problem.HasParameterBlock(&cp.g[static_cast<size_t>(z)])) {
            ordering.AddElementToGroup(&cp.g[static_cast<size_t>(z)], 1);
        }
    }
}

std::shared_ptr<ceres::ParameterBlockOrdering> schur_ordering(const ceres::Problem& problem,
                                                              ChannelProblem& cp) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    add_to_ordering(problem, cp, *ordering);
    return ordering;
}

ceres::Solver::Options solver_options(const DebevecParams& params,
                                      bool linear,
                                      std::shared_ptr<ceres::ParameterBlockOrdering> ordering) {
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_SCHUR;
    options.linear_solver_ordering = std::move(ordering);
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
    return options;
}

StageSummary summarize(const ceres::Solver::Summary& summary) {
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

// Builds and solves the problem of D&M eq. (3) for one channel, starting from (g, log_e).
// `robust` adds the optional loss; `ties` are the pairs (z, z+1) held equal (monotonicity).
StageSummary run_stage(ChannelProblem& cp,
                       const DebevecParams& params,
                       bool robust,
                       const std::vector<int>& ties) {
    StageTerms terms;  // outlives the problem, which refers to its objects
    ceres::Problem problem(problem_options());
    add_data_terms(problem, cp, params, robust, terms);
    add_smoothness_terms(problem, cp, params, terms);
    add_ties(problem, cp, ties, terms);
    hold_anchor(problem, cp);
    const ceres::Solver::Options options =
        solver_options(params, !robust, schur_ordering(problem, cp));
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return summarize(summary);
}

// Cross-channel shape prior (DebevecParams::cross_channel), for each pair of channels (a, b)
// and z = 1 .. L−2: μ w(z) (g_a''(z) − g_b''(z)), the term added to D&M eq. (3) in debevec.h
// (eq. X1). A level that no data term or smoothness term of a channel reaches is not a
// parameter of the problem, and its terms are left out.
void add_cross_channel_terms(ceres::Problem& problem,
                             std::vector<ChannelProblem>& cps,
                             const DebevecParams& params,
                             std::vector<std::unique_ptr<detail::CrossChannelCost>>& costs) {
    const int L = cps[0].levels;
    const int nch = static_cast<int>(cps.size());
    for (int z = 1; z + 1 < L; ++z) {
        const double s = params.cross_channel * cps[0].weights[static_cast<size_t>(z)];
        if (s <= 0.0) {
            continue;
        }
        costs.push_back(std::make_unique<detail::CrossChannelCost>(s));
        for (int a = 0; a < nch; ++a) {
            for (int b = a + 1; b < nch; ++b) {
                double* ga = cps[static_cast<size_t>(a)].g.data() + (z - 1);
                double* gb = cps[static_cast<size_t>(b)].g.data() + (z - 1);
                bool present = true;
                for (int k = 0; k < 3; ++k) {
                    present = present && problem.HasParameterBlock(ga + k) &&
                              problem.HasParameterBlock(gb + k);
                }
                if (present) {
                    problem.AddResidualBlock(
                        costs.back().get(), nullptr, ga, ga + 1, ga + 2, gb, gb + 1, gb + 2);
                }
            }
        }
    }
}

// run_stage for all channels at once, coupled by the cross-channel prior: one problem whose
// Schur complement eliminates every channel's ln E_i, leaving the 3L × 3L system in g.
StageSummary run_joint_stage(std::vector<ChannelProblem>& cps,
                             const DebevecParams& params,
                             bool robust,
                             const std::vector<std::vector<int>>& ties) {
    std::vector<StageTerms> terms(cps.size());  // outlive the problem
    std::vector<std::unique_ptr<detail::CrossChannelCost>> cross;
    ceres::Problem problem(problem_options());
    for (size_t c = 0; c < cps.size(); ++c) {
        add_data_terms(problem, cps[c], params, robust, terms[c]);
        add_smoothness_terms(problem, cps[c], params, terms[c]);
        add_ties(problem, cps[c], ties[c], terms[c]);
        hold_anchor(problem, cps[c]);
    }
    add_cross_channel_terms(problem, cps, params, cross);
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (ChannelProblem& cp : cps) {
        add_to_ordering(problem, cp, *ordering);
    }
    const ceres::Solver::Options options = solver_options(params, !robust, std::move(ordering));
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return summarize(summary);
}

// ---- One channel: the stages and the clean-up -----------------------------------------------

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

    // A later stage, started from the previous one's solution.
    void add_stage(StageSummary s) {
        last = std::move(s);
        iterations += last.iterations;
        converged = converged && last.converged;
    }
};

// Initial guess: a linear camera, g0(z) = ln((z + ½) / L) shifted to g0(mid) = 0, and
// ln E_i as the weighted mean of g0(Z_ij) − ln Δt_j.
void initial_guess(ChannelProblem& cp) {
    const int L = cp.levels;
    const int P = cp.frames;
    const size_t N = cp.used.size();
    const int mid = L / 2;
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
}

// Monotonicity g(z) <= g(z+1) by a primal active set: tie every decreasing pair, re-solve
// from the current solution, and repeat while new decreases appear (ties are never
// released, so at most L rounds; in practice 1-4). Each round is one linear solve (or a
// robust one), far cheaper than a hinge penalty, which took ~40 Levenberg–Marquardt
// iterations, or a reparameterisation of g as a cumulative sum of non-negative increments
// (exact with Ceres bounds, but every data term would depend on up to L/2 increments: a
// dense Jacobian). Keeping ties that the exact optimum might release makes the result a
// slight over-flattening of the constrained optimum, only where the free fit decreased.
void solve_monotonic(ChannelProblem& cp,
                     const DebevecParams& params,
                     bool robust,
                     ChannelOutcome& out) {
    const int L = cp.levels;
    std::vector<int> ties;
    std::vector<uint8_t> tied(static_cast<size_t>(L), 0);
    while (out.last.usable && out.rounds < L) {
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
        out.add_stage(run_stage(cp, params, robust, ties));
        ++out.rounds;
    }
}

// A usable solve and a finite curve, or the error saying which failed.
Result<void> check_solution(const std::vector<double>& g, const StageSummary& last) {
    if (!last.usable) {
        return make_error(ErrorCode::kInternal, "", "Ceres failed: " + last.message);
    }
    for (double v : g) {
        if (!std::isfinite(v)) {
            return make_error(ErrorCode::kNotConverged,
                              "",
                              "the solver produced a non-finite response (" + last.message + ")");
        }
    }
    return {};
}

// Removes the ties' residual differences (~1e-6) outward from the anchor g(L/2), which
// stays. Returns the largest decrease g(z) − g(z+1) before the clean-up.
double flatten_ties(std::vector<double>& g) {
    const int L = static_cast<int>(g.size());
    const int mid = L / 2;
    double max_violation = 0.0;
    for (int z = 0; z + 1 < L; ++z) {
        max_violation =
            std::max(max_violation, g[static_cast<size_t>(z)] - g[static_cast<size_t>(z + 1)]);
    }
    for (int z = mid + 1; z < L; ++z) {
        g[static_cast<size_t>(z)] =
            std::max(g[static_cast<size_t>(z)], g[static_cast<size_t>(z - 1)]);
    }
    for (int z = mid - 1; z >= 0; --z) {
        g[static_cast<size_t>(z)] =
            std::min(g[static_cast<size_t>(z)], g[static_cast<size_t>(z + 1)]);
    }
    return max_violation;
}

// RMS of the unweighted residual g(Z_ij) − ln E_i − ln Δt_j over the data terms of non-zero
// weight, whose number goes to `equations`.
double rms_residual(const ChannelProblem& cp, size_t* equations) {
    const int P = cp.frames;
    double sse = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < cp.used.size(); ++i) {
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
            ++n;
        }
    }
    *equations = n;
    return n > 0 ? std::sqrt(sse / static_cast<double>(n)) : 0.0;
}

// The channel's stages: the linear solve of D&M eq. (3) from a linear camera; the robust
// loss from there (non-convex for Cauchy, hence the good starting point); the monotonicity
// rounds; then the checks, the tie clean-up and the residual statistics.
ChannelOutcome solve_channel(ChannelProblem& cp, const DebevecParams& params) {
    ChannelOutcome out;
    initial_guess(cp);
    const bool robust = params.loss != RobustLoss::kNone;
    out.first = run_stage(cp, params, false, {});
    out.last = out.first;
    out.iterations = out.first.iterations;
    out.converged = out.first.converged;
    if (out.first.usable && robust) {
        out.add_stage(run_stage(cp, params, true, {}));
    }
    if (params.monotonic) {
        solve_monotonic(cp, params, robust, out);
    }
    if (auto ok = check_solution(cp.g, out.last); !ok.ok()) {
        out.error = ok.error();
        return out;
    }
    if (params.monotonic) {
        out.max_violation = flatten_ties(cp.g);
    }
    out.rms = rms_residual(cp, &out.equations);
    out.ok = true;
    return out;
}

// The stages of solve_channel for the three channels jointly (cross_channel > 0): the linear
// solve, the robust one, and monotonicity rounds in which every channel's new decreasing pairs
// are tied at once; then each channel's checks, clean-up and statistics.
std::vector<ChannelOutcome> solve_joint(std::vector<ChannelProblem>& cps,
                                        const DebevecParams& params) {
    std::vector<ChannelOutcome> outs(cps.size());
    for (ChannelProblem& cp : cps) {
        initial_guess(cp);
    }
    const bool robust = params.loss != RobustLoss::kNone;
    std::vector<std::vector<int>> ties(cps.size());
    ChannelOutcome joint;
    joint.first = run_joint_stage(cps, params, false, ties);
    joint.last = joint.first;
    joint.iterations = joint.first.iterations;
    joint.converged = joint.first.converged;
    if (joint.first.usable && robust) {
        joint.add_stage(run_joint_stage(cps, params, true, ties));
    }
    const int L = cps[0].levels;
    std::vector<std::vector<uint8_t>> tied(cps.size(), std::vector<uint8_t>(L, 0));
    while (params.monotonic && joint.last.usable && joint.rounds < L) {
        bool added = false;
        for (size_t c = 0; c < cps.size(); ++c) {
            const std::vector<double>& g = cps[c].g;
            for (int z = 0; z + 1 < L; ++z) {
                if (!tied[c][static_cast<size_t>(z)] &&
                    g[static_cast<size_t>(z)] > g[static_cast<size_t>(z + 1)] + 1e-9) {
                    tied[c][static_cast<size_t>(z)] = 1;
                    ties[c].push_back(z);
                    added = true;
                }
            }
        }
        if (!added) {
            break;
        }
        joint.add_stage(run_joint_stage(cps, params, robust, ties));
        ++joint.rounds;
    }
    for (size_t c = 0; c < cps.size(); ++c) {
        ChannelOutcome& out = outs[c];
        out = joint;
        if (auto ok = check_solution(cps[c].g, out.last); !ok.ok()) {
            out.error = ok.error();
            continue;
        }
        if (params.monotonic) {
            out.max_violation = flatten_ties(cps[c].g);
        }
        out.rms = rms_residual(cps[c], &out.equations);
        out.ok = true;
    }
    return outs;
}

// ---- All channels, and the result ------------------------------------------------------------

// The channels in parallel (each solve is single-threaded and deterministic).
Result<std::vector<ChannelOutcome>> solve_channels(std::vector<ChannelProblem>& problems,
                                                   const DebevecParams& params,
                                                   const ProgressFn& progress) {
    const int nch = static_cast<int>(problems.size());
    std::vector<ChannelOutcome> outcomes(problems.size());
    std::mutex progress_mutex;
    int done = 0;
    try {
        if (params.cross_channel > 0.0 && nch == 3) {
            outcomes = solve_joint(problems, params);
            if (progress) {
                progress(1.0);
            }
            return outcomes;
        }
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
    return outcomes;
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

// Folds the channels' outcomes into the report and their curves (expanded from the 16-bit
// bins to every code) into result.curve; the first failed channel's error, named.
Result<void> collect_channels(const std::vector<ChannelProblem>& problems,
                              const std::vector<ChannelOutcome>& outcomes,
                              int codes,
                              DebevecResult& result) {
    const int nch = static_cast<int>(problems.size());
    ResponseReport& rep = result.report;
    rep.converged = true;
    result.curve.levels = codes;
    for (int c = 0; c < nch; ++c) {
        const ChannelOutcome& o = outcomes[static_cast<size_t>(c)];
        const std::string name = channel_name(c, nch);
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
        std::vector<double> full = static_cast<int>(g.size()) == codes ? g : expand_bins(g, codes);
        if (nch == 1) {
            rep.rms_residual[0] = rep.rms_residual[1] = rep.rms_residual[2] = o.rms;
            result.curve.g = {full, full, full};
        } else {
            rep.rms_residual[c] = o.rms;
            result.curve.g[static_cast<size_t>(c)] = std::move(full);
        }
    }
    return {};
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
    if (!std::isfinite(cross_channel) || cross_channel < 0.0) {
        std::ostringstream s;
        s << "cross-channel weight must be finite and >= 0, got " << cross_channel;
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
    std::vector<CodeView> views;
    views.reserve(frames.size());
    for (const CodeImage& f : frames) {
        views.push_back(CodeView::of(f));
    }
    return recover_response_debevec(
        std::span<const CodeView>(views), exposure_values, params, progress);
}

Result<DebevecResult> recover_response_debevec(std::span<const CodeView> frames,
                                               std::span<const double> exposure_values,
                                               const DebevecParams& params,
                                               const ProgressFn& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(check_inputs(frames, exposure_values));

    const CodeView& f0 = frames[0];
    const int codes = f0.levels();
    DebevecResult result;
    if (f0.bits == 16 && params.sixteen_bit == SixteenBitMode::kLinear) {
        result.curve = ResponseCurve::linear(codes);
        result.report.converged = true;
        result.report.message = "16-bit input taken as linear (no solve)";
        result.report.levels_solved = 0;
        return result;
    }
    // The unknown levels: every code of 8-bit input, `levels_16bit` bins of 16-bit input
    // (a code's bin is code >> shift).
    const int L = f0.bits == 16 ? params.levels_16bit : codes;
    int shift = 0;
    while ((codes >> shift) > L) {
        ++shift;
    }

    const std::vector<SamplePixel> samples =
        select_samples(frames, exposure_values, params.samples, &result.report.selection);
    if (samples.empty()) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          "no usable sample pixels: every pixel is clipped (code 0 or " +
                              std::to_string(codes - 1) + ") in some channel of every frame");
    }
    std::vector<ChannelProblem> problems;
    for (int c = 0; c < f0.channels; ++c) {
        HDR_ASSIGN_OR_RETURN(
            ChannelProblem cp,
            make_channel_problem(frames, exposure_values, samples, params.weighting, c, L, shift));
        problems.push_back(std::move(cp));
    }
    HDR_ASSIGN_OR_RETURN(const std::vector<ChannelOutcome> outcomes,
                         solve_channels(problems, params, progress));

    result.report.samples_used = samples.size();
    result.report.levels_solved = L;
    HDR_RETURN_IF_ERROR(collect_channels(problems, outcomes, codes, result));
    result.report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace hdr::response
