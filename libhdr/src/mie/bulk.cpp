// SPDX-License-Identifier: MIT
#include "hdr/mie/bulk.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/parallel_impl.h"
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

// Runs fn(i) for i in [0, count) on up to `threads` threads (0: all cores).
template <typename Fn>
void run_parallel(int threads, size_t count, Fn&& fn) {
    hdr::detail::run_in_arena(threads, [&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 8),
                          [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t i = r.begin(); i != r.end(); ++i) {
                                  fn(i);
                              }
                          });
    });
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

using Solvers = tbb::enumerable_thread_specific<MieSolver>;

/// The wavelength and what the particle types share there.
struct Wavelength {
    double um = 0.0;  // λ in vacuum, µm
    Complex n_med;    // host index at λ
    double k = 0.0;   // wavenumber in the host 2π Re(n_med)/λ, µm⁻¹
};

/// σ_s, σ_t and σ_s·g summed over particle types, µm⁻¹.
struct ScatteringSums {
    double sigma_s = 0.0;
    double sigma_t = 0.0;
    double g_sigma_s = 0.0;
};

/// The index of `spectrum` at λ, checked as check_index; errors are prefixed with `what`.
Result<Complex> index_at(const ComplexSpectrum& spectrum,
                         double wavelength_um,
                         const std::string& what) {
    Result<Complex> n = spectrum.at(wavelength_um);
    if (!n.ok()) {
        return n.error().with_context(what);
    }
    HDR_RETURN_IF_ERROR(check_index(what, *n));
    return *n;
}

/// C_ext, C_sca and g of the sphere at each radius node (relative index m), in parallel into
/// per-node slots; nodes without particles are skipped. A failed solve is an error naming the
/// type (`where`), the radius and the wavelength.
Result<std::vector<NodeResult>> solve_nodes(const std::vector<RadiusNode>& nodes,
                                            Complex m,
                                            const Wavelength& wl,
                                            const std::string& where,
                                            int threads,
                                            Solvers& solvers) {
    std::vector<NodeResult> res(nodes.size());
    std::vector<Error> errors(nodes.size());
    std::vector<char> failed(nodes.size(), 0);
    run_parallel(threads, nodes.size(), [&](size_t i) {
        if (nodes[i].number_density == 0.0 && nodes[i].coarse_number_density == 0.0) {
            return;
        }
        MieSolver& s = solvers.local();
        const double r = nodes[i].radius_um;
        const Complex x = 2.0 * M_PI * r * wl.n_med / wl.um;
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
                                          " µm, wavelength " + num(wl.um) + " µm");
        }
    }
    return res;
}

/// One type's σ_s,i = Σ C_sca N, σ_t,i = Σ C_ext N and g_i = Σ g C_sca N / σ_s,i over its
/// nodes (bulk.h's model), with the nested coarse rule's error estimate. Summed serially in
/// node order, so the result does not depend on the thread count. `sums` gets the µm⁻¹ sums.
SpeciesProperties sum_species(const std::string& name,
                              const std::vector<RadiusNode>& nodes,
                              const std::vector<NodeResult>& res,
                              ScatteringSums& sums) {
    SpeciesProperties sp;
    sp.name = name;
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
    sums = {s_f, t_f, gs_f};
    return sp;
}

/// The σ_s-weighted phase function over the particle types (bulk.h: p = Σ C_sca p_r N / σ_s),
/// on the angle grid of PhaseTableOptions, accumulated type by type.
class PhaseSums {
public:
    explicit PhaseSums(const PhaseTableOptions& options)
        : theta_(PhaseTable::make_theta_grid(options)),
          mu_(theta_.size()),
          intensity_(theta_.size(), 0.0) {
        for (size_t j = 0; j < theta_.size(); ++j) {
            mu_[j] = std::cos(theta_[j]);
        }
    }

    /// Adds one type's Σ C_sca p(θ_j) N over its phase-table radius nodes `pn` (relative
    /// index m). Fixed chunks summed in order: deterministic for any thread count.
    Result<void> add(const std::vector<RadiusNode>& pn,
                     Complex m,
                     const Wavelength& wl,
                     int threads,
                     Solvers& solvers) {
        const size_t chunks = std::min<size_t>(pn.size(), 32);
        std::vector<std::vector<double>> part(chunks, std::vector<double>(mu_.size(), 0.0));
        std::vector<double> part_sca(chunks, 0.0);
        std::vector<char> failed(chunks, 0);
        std::vector<Error> errors(chunks);
        run_parallel(threads, chunks, [&](size_t c) {
            MieSolver& s = solvers.local();
            const size_t lo = c * pn.size() / chunks, hi = (c + 1) * pn.size() / chunks;
            for (size_t i = lo; i < hi; ++i) {
                if (pn[i].number_density == 0.0) {
                    continue;
                }
                const double r = pn[i].radius_um;
                const Complex x = 2.0 * M_PI * r * wl.n_med / wl.um;
                if (auto ok = s.solve(m, x); !ok.ok()) {
                    failed[c] = 1;
                    errors[c] = ok.error();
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
                    s, mu_, c_sca * pn[i].number_density / (4.0 * M_PI * sum), part[c]);
            }
        });
        for (size_t c = 0; c < chunks; ++c) {
            if (failed[c]) {
                return errors[c];
            }
            for (size_t j = 0; j < mu_.size(); ++j) {
                intensity_[j] += part[c][j];
            }
            sigma_s_ += part_sca[c];
        }
        return {};
    }

    /// The PhaseTable Σ C_sca p N / σ_s, or the isotropic one when nothing scatters.
    Result<PhaseTable> table() && {
        const bool any =
            std::any_of(intensity_.begin(), intensity_.end(), [](double v) { return v > 0.0; });
        if (!any || !(sigma_s_ > 0.0)) {
            // No scatterers: the phase function is undefined; use the isotropic one.
            std::fill(intensity_.begin(), intensity_.end(), 1.0 / (4.0 * M_PI));
        } else {
            // Σ C_sca p N / σ_s: integrates to 1 up to the angular quadrature error, which
            // PhaseTable::normalisation() then reports.
            for (double& v : intensity_) {
                v /= sigma_s_;
            }
        }
        return PhaseTable::from_samples(std::move(theta_), std::move(intensity_));
    }

private:
    std::vector<double> theta_;
    std::vector<double> mu_;
    std::vector<double> intensity_;
    double sigma_s_ = 0.0;  // σ_s on the phase-table nodes, µm⁻¹
};

/// One particle type at one wavelength: its cross sections over the radius quadrature, and
/// its share of the phase function when `phase` is given. Errors name the type.
Result<SpeciesProperties> add_species(const ParticleType& type,
                                      const Wavelength& wl,
                                      const BulkOptions& options,
                                      Solvers& solvers,
                                      ScatteringSums& sums,
                                      PhaseSums* phase) {
    const std::string where = "particle type '" + type.name + "'";
    HDR_ASSIGN_OR_RETURN(const Complex n_p, index_at(type.n_particle, wl.um, where));
    auto nodes = type.size.discretize(type.concentration, wl.k, options.quadrature);
    if (!nodes.ok()) {
        return nodes.error().with_context(where);
    }
    const Complex m = n_p / wl.n_med;
    HDR_ASSIGN_OR_RETURN(const std::vector<NodeResult> res,
                         solve_nodes(*nodes, m, wl, where, options.threads, solvers));
    SpeciesProperties sp = sum_species(type.name, *nodes, res, sums);
    if (phase) {
        // Its own, coarser radius step: p varies slower with r than C_sca does.
        QuadratureOptions pq = options.quadrature;
        pq.max_dx = options.phase_max_dx;
        auto pn = type.size.discretize(type.concentration, wl.k, pq);
        if (!pn.ok()) {
            return pn.error().with_context(where + " (phase table)");
        }
        if (Result<void> r = phase->add(*pn, m, wl, options.threads, solvers); !r.ok()) {
            return r.error().with_context(where + " (phase table)");
        }
    }
    return sp;
}

}  // namespace

Result<void> BulkOptions::validate() const {
    HDR_RETURN_IF_ERROR(quadrature.validate());
    if (phase_table) {
        HDR_RETURN_IF_ERROR(phase.validate());
        if (!(std::isfinite(phase_max_dx) && phase_max_dx > 0.0)) {
            return bad("bulk options: phase_max_dx " + num(phase_max_dx) + " must be > 0");
        }
    }
    if (threads < 0) {
        return bad("bulk options: threads " + std::to_string(threads) + " must be ≥ 0");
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
    HDR_ASSIGN_OR_RETURN(const Complex n_med, index_at(n_medium, wavelength_um, "host"));
    const Wavelength wl{wavelength_um, n_med, 2.0 * M_PI * n_med.real() / wavelength_um};

    BulkProperties out;
    out.wavelength_um = wavelength_um;
    out.n_medium = n_med;
    // Host absorption 4π Im(n_med)/λ (Frisvad §3, host absorption term).
    const double host = 4.0 * M_PI * n_med.imag() / wavelength_um;  // µm⁻¹

    std::optional<PhaseSums> phase;
    if (options.phase_table) {
        phase.emplace(options.phase);
    }
    ScatteringSums total;  // µm⁻¹
    Solvers solvers;
    for (const ParticleType& type : particles) {
        ScatteringSums sums;
        HDR_ASSIGN_OR_RETURN(
            SpeciesProperties sp,
            add_species(type, wl, options, solvers, sums, phase ? &*phase : nullptr));
        total.sigma_s += sums.sigma_s;
        total.sigma_t += sums.sigma_t;
        total.g_sigma_s += sums.g_sigma_s;
        out.rel_error_estimate = std::max(out.rel_error_estimate, sp.rel_error_estimate);
        out.species.push_back(std::move(sp));
    }
    out.sigma_s = total.sigma_s * kPerUmToPerMm;
    out.sigma_t = (total.sigma_t + host) * kPerUmToPerMm;
    out.sigma_a = out.sigma_t - out.sigma_s;
    out.host_absorption = host * kPerUmToPerMm;
    out.g = total.sigma_s > 0.0 ? total.g_sigma_s / total.sigma_s : 0.0;
    out.bulk_index = Complex(n_med.real(),
                             (total.sigma_t + host - total.sigma_s) * wavelength_um / (4.0 * M_PI));
    if (phase) {
        Result<PhaseTable> table = std::move(*phase).table();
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
        HDR_ASSIGN_OR_RETURN(BulkProperties b, compute_bulk(n_medium, particles, wl[i], options));
        out.push_back(std::move(b));
        if (progress) {
            progress(static_cast<double>(i + 1) / static_cast<double>(wl.size()));
        }
    }
    return out;
}

}  // namespace hdr::mie
