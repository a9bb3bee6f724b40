// SPDX-License-Identifier: MIT
#include "hdr/mie/bulk.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "mie/errors_impl.h"

namespace hdr::mie {
namespace {

using detail::bad;
using detail::num;

std::string fmt(Complex z) {
    std::ostringstream os;
    os.precision(9);
    os << z.real() << (z.imag() < 0 ? "-" : "+") << std::abs(z.imag()) << "i";
    return os.str();
}

constexpr double kPerUmToPerMm = 1000.0;

Result<void> check_index(const std::string& what, Complex n) {
    if (!std::isfinite(n.real()) || !std::isfinite(n.imag()) || n.real() <= 0.0 || n.imag() < 0.0) {
        return bad(what + " index " + fmt(n) +
                   ": need finite, Re > 0 and Im ≥ 0 (m = n + iκ, κ ≥ 0 absorbing)");
    }
    return {};
}

struct NodeResult {
    double c_ext = 0.0;  // µm²
    double c_sca = 0.0;  // µm²
    double g = 0.0;
};

// Runs fn(i) for i in [0, count) on up to max_threads threads (0: default arena).
template <typename Fn>
void run_parallel(int max_threads, size_t count, Fn&& fn) {
    auto body = [&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 8),
                          [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t i = r.begin(); i != r.end(); ++i) {
                                  fn(i);
                              }
                          });
    };
    if (max_threads == 1) {
        for (size_t i = 0; i < count; ++i) {
            fn(i);
        }
    } else if (max_threads > 1) {
        tbb::task_arena arena(max_threads);
        arena.execute(body);
    } else {
        body();
    }
}

// p(μ_j) · Σ(2n+1)(|a|²+|b|²)·4π, i.e. |S1|² + |S2|², for all μ_j, accumulated with weight w.
void accumulate_intensity(const MieSolver& s,
                          std::span<const double> mu,
                          double w,
                          std::span<double> out) {
    const auto a = s.a();
    const auto b = s.b();
    const int nt = s.n_terms();
    for (size_t j = 0; j < mu.size(); ++j) {
        const double m = mu[j];
        double pi_prev = 0.0, pi = 1.0;
        double s1r = 0, s1i = 0, s2r = 0, s2i = 0;
        for (int n = 1; n <= nt; ++n) {
            const double dn = n;
            const double tau = dn * m * pi - (dn + 1.0) * pi_prev;
            const double c = (2.0 * dn + 1.0) / (dn * (dn + 1.0));
            const Complex an = a[static_cast<size_t>(n - 1)];
            const Complex bn = b[static_cast<size_t>(n - 1)];
            const double cp = c * pi, ct = c * tau;
            s1r += an.real() * cp + bn.real() * ct;
            s1i += an.imag() * cp + bn.imag() * ct;
            s2r += an.real() * ct + bn.real() * cp;
            s2i += an.imag() * ct + bn.imag() * cp;
            const double pi_next = ((2.0 * dn + 1.0) * m * pi - (dn + 1.0) * pi_prev) / dn;
            pi_prev = pi;
            pi = pi_next;
        }
        out[j] += w * (s1r * s1r + s1i * s1i + s2r * s2r + s2i * s2i);
    }
}

}  // namespace

ComplexSpectrum ComplexSpectrum::constant(Complex value) {
    ComplexSpectrum s;
    s.constant_ = value;
    return s;
}

Result<ComplexSpectrum> ComplexSpectrum::table(std::vector<double> wavelength_um,
                                               std::vector<Complex> values) {
    if (wavelength_um.empty() || wavelength_um.size() != values.size()) {
        return bad("spectral index table: need ≥ 1 wavelength and as many values (got " +
                   std::to_string(wavelength_um.size()) + " and " + std::to_string(values.size()) +
                   ")");
    }
    for (size_t i = 0; i < wavelength_um.size(); ++i) {
        if (!(std::isfinite(wavelength_um[i]) && wavelength_um[i] > 0.0) ||
            (i > 0 && !(wavelength_um[i] > wavelength_um[i - 1]))) {
            return bad("spectral index table: wavelength #" + std::to_string(i) + " = " +
                       num(wavelength_um[i]) + " µm: must be > 0 and strictly increasing");
        }
        if (!std::isfinite(values[i].real()) || !std::isfinite(values[i].imag())) {
            return bad("spectral index table: value #" + std::to_string(i) + " is not finite");
        }
    }
    ComplexSpectrum s;
    s.wavelength_um_ = std::move(wavelength_um);
    s.values_ = std::move(values);
    return s;
}

Result<Complex> ComplexSpectrum::at(double wavelength_um) const {
    if (wavelength_um_.empty()) {
        return constant_;
    }
    constexpr double kTol = 1e-9;
    const double lo = wavelength_um_.front(), hi = wavelength_um_.back();
    if (!(wavelength_um >= lo - kTol && wavelength_um <= hi + kTol)) {
        return bad("wavelength " + num(wavelength_um) + " µm is outside the index table [" +
                   num(lo) + ", " + num(hi) + "] µm");
    }
    if (wavelength_um <= lo) {
        return values_.front();
    }
    if (wavelength_um >= hi) {
        return values_.back();
    }
    const auto it = std::upper_bound(wavelength_um_.begin(), wavelength_um_.end(), wavelength_um);
    const size_t i = static_cast<size_t>(it - wavelength_um_.begin());
    const double t =
        (wavelength_um - wavelength_um_[i - 1]) / (wavelength_um_[i] - wavelength_um_[i - 1]);
    return (1.0 - t) * values_[i - 1] + t * values_[i];
}

Result<void> BulkOptions::validate() const {
    HDR_RETURN_IF_ERROR(quadrature.validate());
    if (phase_table) {
        HDR_RETURN_IF_ERROR(phase.validate());
        if (!(std::isfinite(phase_max_dx) && phase_max_dx > 0.0)) {
            return bad("bulk options: phase_max_dx " + num(phase_max_dx) + " must be > 0");
        }
    }
    if (max_threads < 0) {
        return bad("bulk options: max_threads " + std::to_string(max_threads) + " must be ≥ 0");
    }
    return {};
}

Result<void> WavelengthGrid::validate() const {
    if (!(std::isfinite(first_um) && first_um > 0.0 && std::isfinite(last_um) &&
          last_um >= first_um && std::isfinite(step_um) && step_um > 0.0)) {
        return bad("wavelength grid " + num(first_um) + ".." + num(last_um) + " step " +
                   num(step_um) + " µm: need 0 < first ≤ last and step > 0");
    }
    if ((last_um - first_um) / step_um > 1e6) {
        return bad("wavelength grid: more than 1e6 wavelengths");
    }
    return {};
}

std::vector<double> WavelengthGrid::wavelengths_um() const {
    std::vector<double> w;
    const int n = static_cast<int>(std::floor((last_um - first_um) / step_um + 1e-9)) + 1;
    for (int i = 0; i < n; ++i) {
        w.push_back(first_um + i * step_um);
    }
    return w;
}

std::string BulkProperties::to_string() const {
    std::ostringstream os;
    os.precision(6);
    os << "BulkProperties{λ=" << wavelength_um << " µm, σ_s=" << sigma_s << ", σ_a=" << sigma_a
       << ", σ_t=" << sigma_t << " /mm, g=" << g << ", host=" << host_absorption << " /mm, "
       << species.size() << " types, err≈" << rel_error_estimate << "}";
    return os.str();
}

Result<BulkProperties> compute_bulk(const ComplexSpectrum& n_medium,
                                    std::span<const ParticleType> particles,
                                    double wavelength_um,
                                    const BulkOptions& options) {
    HDR_RETURN_IF_ERROR(options.validate());
    if (!(std::isfinite(wavelength_um) && wavelength_um > 0.0)) {
        return bad("wavelength " + num(wavelength_um) + " µm: must be finite and > 0");
    }
    auto n_med_r = n_medium.at(wavelength_um);
    if (!n_med_r.ok()) {
        return n_med_r.error().with_context("host");
    }
    const Complex n_med = *n_med_r;
    HDR_RETURN_IF_ERROR(check_index("host", n_med));
    const double k = 2.0 * M_PI * n_med.real() / wavelength_um;  // µm⁻¹

    BulkProperties out;
    out.wavelength_um = wavelength_um;
    out.n_medium = n_med;
    // Host absorption 4π Im(n_med)/λ (Frisvad §3, host absorption term).
    const double host = 4.0 * M_PI * n_med.imag() / wavelength_um;  // µm⁻¹

    std::vector<double> theta, mu, intensity;
    if (options.phase_table) {
        theta = PhaseTable::make_theta_grid(options.phase);
        mu.resize(theta.size());
        for (size_t j = 0; j < theta.size(); ++j) {
            mu[j] = std::cos(theta[j]);
        }
        intensity.assign(theta.size(), 0.0);
    }

    double sigma_s = 0.0, sigma_t_particles = 0.0, g_weighted = 0.0;  // µm⁻¹
    double phase_sigma_s = 0.0;  // σ_s on the phase-table nodes, µm⁻¹
    tbb::enumerable_thread_specific<MieSolver> solvers;
    for (const ParticleType& type : particles) {
        const std::string where = "particle type '" + type.name + "'";
        auto n_p_r = type.n_particle.at(wavelength_um);
        if (!n_p_r.ok()) {
            return n_p_r.error().with_context(where);
        }
        const Complex n_p = *n_p_r;
        if (auto ok = check_index(where, n_p); !ok.ok()) {
            return ok.error();
        }
        auto nodes_r = type.size.discretize(type.concentration, k, options.quadrature);
        if (!nodes_r.ok()) {
            return nodes_r.error().with_context(where);
        }
        const std::vector<RadiusNode>& nodes = *nodes_r;
        const Complex m = n_p / n_med;
        std::vector<NodeResult> res(nodes.size());
        std::vector<Error> errors(nodes.size());
        std::vector<char> failed(nodes.size(), 0);
        run_parallel(options.max_threads, nodes.size(), [&](size_t i) {
            if (nodes[i].number_density == 0.0 && nodes[i].coarse_number_density == 0.0) {
                return;
            }
            MieSolver& s = solvers.local();
            const double r = nodes[i].radius_um;
            const Complex x = 2.0 * M_PI * r * n_med / wavelength_um;
            if (auto ok = s.solve(m, x); !ok.ok()) {
                failed[i] = 1;
                errors[i] = ok.error();
                return;
            }
            const SphereResult q = s.efficiencies();
            const double geo = M_PI * r * r;
            res[i] = {q.q_ext * geo, q.q_sca * geo, q.g};
        });
        for (size_t i = 0; i < nodes.size(); ++i) {
            if (failed[i]) {
                return errors[i].with_context(where + ", radius " + num(nodes[i].radius_um) +
                                              " µm, wavelength " + num(wavelength_um) + " µm");
            }
        }
        // Serial sums: results independent of the thread count.
        SpeciesProperties sp;
        sp.name = type.name;
        sp.n_nodes = static_cast<int>(nodes.size());
        double s_f = 0, t_f = 0, gs_f = 0, s_c = 0, t_c = 0, n_tot = 0, v_tot = 0;
        for (size_t i = 0; i < nodes.size(); ++i) {
            const double nf = nodes[i].number_density, nc = nodes[i].coarse_number_density;
            s_f += res[i].c_sca * nf;
            t_f += res[i].c_ext * nf;
            gs_f += res[i].g * res[i].c_sca * nf;
            s_c += res[i].c_sca * nc;
            t_c += res[i].c_ext * nc;
            n_tot += nf;
            const double r = nodes[i].radius_um;
            v_tot += nf * (4.0 * M_PI / 3.0) * r * r * r;
        }
        sp.sigma_s = s_f * kPerUmToPerMm;
        sp.sigma_t = t_f * kPerUmToPerMm;
        sp.g = s_f > 0.0 ? gs_f / s_f : 0.0;
        sp.number_density = n_tot;
        sp.volume_fraction = v_tot;
        const double es = s_f > 0.0 ? std::abs(s_f - s_c) / s_f : 0.0;
        const double et = t_f != 0.0 ? std::abs(t_f - t_c) / std::abs(t_f) : 0.0;
        sp.rel_error_estimate = std::max(es, et);
        sigma_s += s_f;
        sigma_t_particles += t_f;
        g_weighted += gs_f;
        out.rel_error_estimate = std::max(out.rel_error_estimate, sp.rel_error_estimate);
        out.species.push_back(sp);

        if (options.phase_table) {
            QuadratureOptions pq = options.quadrature;
            pq.max_dx = options.phase_max_dx;
            auto pn_r = type.size.discretize(type.concentration, k, pq);
            if (!pn_r.ok()) {
                return pn_r.error().with_context(where + " (phase table)");
            }
            const std::vector<RadiusNode>& pn = *pn_r;
            // Fixed chunks summed in order: deterministic for any thread count.
            const size_t chunks = std::min<size_t>(pn.size(), 32);
            std::vector<std::vector<double>> part(chunks, std::vector<double>(mu.size(), 0.0));
            std::vector<double> part_sca(chunks, 0.0);
            std::vector<char> pfailed(chunks, 0);
            std::vector<Error> perrors(chunks);
            run_parallel(options.max_threads, chunks, [&](size_t c) {
                MieSolver& s = solvers.local();
                const size_t lo = c * pn.size() / chunks, hi = (c + 1) * pn.size() / chunks;
                for (size_t i = lo; i < hi; ++i) {
                    if (pn[i].number_density == 0.0) {
                        continue;
                    }
                    const double r = pn[i].radius_um;
                    const Complex x = 2.0 * M_PI * r * n_med / wavelength_um;
                    if (auto ok = s.solve(m, x); !ok.ok()) {
                        pfailed[c] = 1;
                        perrors[c] = ok.error();
                        return;
                    }
                    // C_sca p(θ) N = (|S1|²+|S2|²)/(4π Σ) · C_sca N.
                    const double sum = s.scattering_sum();
                    if (sum <= 0.0) {
                        continue;
                    }
                    const double c_sca = s.efficiencies().q_sca * M_PI * r * r;
                    part_sca[c] += c_sca * pn[i].number_density;
                    accumulate_intensity(
                        s, mu, c_sca * pn[i].number_density / (4.0 * M_PI * sum), part[c]);
                }
            });
            for (size_t c = 0; c < chunks; ++c) {
                if (pfailed[c]) {
                    return perrors[c].with_context(where + " (phase table)");
                }
                for (size_t j = 0; j < mu.size(); ++j) {
                    intensity[j] += part[c][j];
                }
                phase_sigma_s += part_sca[c];
            }
        }
    }
    out.sigma_s = sigma_s * kPerUmToPerMm;
    out.sigma_t = (sigma_t_particles + host) * kPerUmToPerMm;
    out.sigma_a = out.sigma_t - out.sigma_s;
    out.host_absorption = host * kPerUmToPerMm;
    out.g = sigma_s > 0.0 ? g_weighted / sigma_s : 0.0;
    out.bulk_index =
        Complex(n_med.real(), (sigma_t_particles + host - sigma_s) * wavelength_um / (4.0 * M_PI));
    if (options.phase_table) {
        const bool any =
            std::any_of(intensity.begin(), intensity.end(), [](double v) { return v > 0.0; });
        if (!any || !(phase_sigma_s > 0.0)) {
            // No scatterers: the phase function is undefined; use the isotropic one.
            std::fill(intensity.begin(), intensity.end(), 1.0 / (4.0 * M_PI));
        } else {
            // Σ C_sca p N / σ_s: integrates to 1 up to the angular quadrature error, which
            // PhaseTable::normalisation() then reports.
            for (double& v : intensity) {
                v /= phase_sigma_s;
            }
        }
        auto table = PhaseTable::from_samples(std::move(theta), std::move(intensity));
        if (!table.ok()) {
            return table.error().with_context("bulk phase table");
        }
        out.phase = std::move(*table);
    }
    return out;
}

Result<std::vector<BulkProperties>> compute_bulk_spectrum(const ComplexSpectrum& n_medium,
                                                          std::span<const ParticleType> particles,
                                                          const WavelengthGrid& grid,
                                                          const BulkOptions& options,
                                                          const ProgressFn& progress) {
    HDR_RETURN_IF_ERROR(grid.validate());
    const std::vector<double> wl = grid.wavelengths_um();
    std::vector<BulkProperties> out;
    out.reserve(wl.size());
    for (size_t i = 0; i < wl.size(); ++i) {
        auto r = compute_bulk(n_medium, particles, wl[i], options);
        if (!r.ok()) {
            return r.error();
        }
        out.push_back(std::move(*r));
        if (progress) {
            progress(static_cast<double>(i + 1) / static_cast<double>(wl.size()));
        }
    }
    return out;
}

}  // namespace hdr::mie
