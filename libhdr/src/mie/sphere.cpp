// SPDX-License-Identifier: MIT
#include "hdr/mie/sphere.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

namespace hdr::mie {
namespace {

// Complex arithmetic is hand-rolled for the hot loops: std::complex division goes through
// the libgcc helper __divdc3 (range-safe but several times slower), and the real-x / real-m
// specialisations below need mixed real/complex expressions anyway. Magnitudes stay far
// below 1e150 inside the documented limits (|ψ_n| ≲ e^(Im x) · O(N), |ξ_n| ≳ e^(−Im x), Im x ≤
// 100), so the plain b̄/|b|² form of division cannot overflow.
inline Complex cdiv(Complex a, Complex b) {
    const double br = b.real(), bi = b.imag();
    const double inv = 1.0 / (br * br + bi * bi);
    return {(a.real() * br + a.imag() * bi) * inv, (a.imag() * br - a.real() * bi) * inv};
}

inline double cdiv(double a, double b) {
    return a / b;
}

inline Complex cinv(Complex b) {
    return cdiv(Complex(1.0, 0.0), b);
}

inline double cinv(double b) {
    return 1.0 / b;
}

inline double norm2(Complex z) {
    return z.real() * z.real() + z.imag() * z.imag();
}

inline double norm2(double z) {
    return z * z;
}

inline Complex to_complex(double v) {
    return {v, 0.0};
}

inline Complex to_complex(Complex v) {
    return v;
}

inline double abs_of(double v) {
    return std::abs(v);
}

inline double abs_of(Complex v) {
    return std::hypot(v.real(), v.imag());
}

std::string fmt(Complex z) {
    std::ostringstream os;
    os.precision(9);
    os << z.real() << (z.imag() < 0 ? "-" : "+") << std::abs(z.imag()) << "i";
    return os.str();
}

std::string fmt_real(double v) {
    std::ostringstream os;
    os.precision(9);
    os << v;
    return os.str();
}

// Above this Im x, ξ_n is recurred directly instead of formed as ψ_n − iχ_n (see solve_impl):
// the difference loses a factor ~e^(2 Im x) ≈ 7 of relative accuracy at Im x = 1.
constexpr double kXiDirectImX = 1.0;

// Rescaling threshold for the unnormalised downward (Miller) recurrence of ψ_n.
constexpr double kMillerBig = 1e200;

// Fills psi[n] = ψ_n(x), n = 0..nmax, by Miller's downward recurrence of the minimal
// solution (B&H eq. 4.89's recurrence f_{n-1} = (2n+1)/x f_n − f_{n+1} for ψ_n = x j_n),
// normalised at n = 0 with ψ_0 = sin x or at n = −1 with ψ_{−1} = cos x, whichever is
// larger. Why not upward: above n ≈ |x| ψ_n is the minimal solution and upward recurrence
// loses all digits (for x = 1e-3, ψ_2 by upward recurrence is wrong in the 3rd digit, which
// spoils a_2 and hence g). Downward recurrence is stable for all n, including the
// oscillatory region n < |x| where errors grow only linearly.
template <typename TX>
void psi_downward(TX x, int nmax, std::vector<TX>& psi) {
    psi.resize(static_cast<size_t>(nmax) + 1);
    const TX inv_x = cinv(x);
    // Start well above nmax; nmax ≥ |x| + 4.3|x|^(1/3) already lies where ψ decays fast, so
    // the starting error (ψ_top = 1, ψ_top+1 = 0) dies out within a few terms.
    const int top = nmax + 16;
    TX f_next = TX(0.0);  // f_{n+1}
    TX f = TX(1e-30);     // f_n at n = top (small start leaves room for growth)
    for (int n = top; n > nmax; --n) {
        const TX f_prev = static_cast<double>(2 * n + 1) * inv_x * f - f_next;
        f_next = f;
        f = f_prev;
        if (abs_of(f) > kMillerBig) {
            f *= 1.0 / kMillerBig;
            f_next *= 1.0 / kMillerBig;
        }
    }
    // Now f = f_nmax, f_next = f_{nmax+1}.
    psi[static_cast<size_t>(nmax)] = f;
    for (int n = nmax; n >= 1; --n) {
        const TX f_prev = static_cast<double>(2 * n + 1) * inv_x * f - f_next;
        f_next = f;
        f = f_prev;
        psi[static_cast<size_t>(n - 1)] = f;
        if (abs_of(f) > kMillerBig) {
            for (int k = n - 1; k <= nmax; ++k) {
                psi[static_cast<size_t>(k)] *= 1.0 / kMillerBig;
            }
            f *= 1.0 / kMillerBig;
            f_next *= 1.0 / kMillerBig;
        }
    }
    // f = f_0, f_next = f_1; f_{-1} = (1/x) f_0 − f_1.
    const TX f_m1 = inv_x * f - f_next;
    const TX s0 = std::sin(x);
    const TX c0 = std::cos(x);
    const TX scale = abs_of(s0) >= abs_of(c0) ? cdiv(s0, f) : cdiv(c0, f_m1);
    for (auto& v : psi) {
        v *= scale;
    }
}

// The series sums of the efficiencies and the asymmetry parameter, over n = 1..N.
struct Sums {
    Complex ext{0.0, 0.0};   // Σ (2n+1)(a_n + b_n)
    double sca = 0.0;        // Σ (2n+1)(|a_n|² + |b_n|²)
    Complex back{0.0, 0.0};  // Σ (2n+1)(−1)^n (a_n − b_n)
    double asym =
        0.0;  // Σ n(n+2)/(n+1) Re(a_n ā_{n+1} + b_n b̄_{n+1}) + (2n+1)/(n(n+1)) Re(a_n b̄_n)

    // Adds term n, given a_{n−1}, b_{n−1} (unused for n = 1).
    void add(int n, Complex an, Complex bn, Complex a_prev, Complex b_prev) {
        const double dn = static_cast<double>(n);
        const double w = 2.0 * dn + 1.0;
        const double sign = n % 2 == 0 ? 1.0 : -1.0;  // (−1)^n
        ext += w * (an + bn);
        sca += w * (norm2(an) + norm2(bn));
        back += (w * sign) * (an - bn);
        // B&H eq. 4.82 style asymmetry sum (B&H p. 120): the cross term pairs n−1 with n.
        if (n >= 2) {
            const double nm = dn - 1.0;
            asym += nm * (nm + 2.0) / (nm + 1.0) *
                    ((a_prev * std::conj(an)).real() + (b_prev * std::conj(bn)).real());
        }
        asym += w / (dn * (dn + 1.0)) * (an * std::conj(bn)).real();
    }
};

// Type of D_n(mx): real only when both m and x are real.
template <typename TM, typename TX>
using TD_of =
    std::conditional_t<std::is_same_v<TM, double> && std::is_same_v<TX, double>, double, Complex>;

// Fills d[n] = D_n(mx), n = 1..N, the logarithmic derivative, by downward recurrence
// (Wiscombe 1980 eq. 18; B&H eq. 4.89): D_{n−1} = n/(mx) − 1/(D_n + n/(mx)), started at
// D = 0 far enough above both N and |mx| (Du 2004 §2: the start must exceed |mx| for weakly
// absorbing large spheres).
template <typename TD>
void log_derivative_downward(TD mx, int nterms, std::vector<TD>& d) {
    const double abs_mx = abs_of(mx);
    const int n_start = static_cast<int>(std::max<double>(nterms, 1.1 * abs_mx)) + 15;
    const TD inv_mx = cinv(mx);
    d.resize(static_cast<size_t>(nterms) + 1);
    TD dn = TD(0.0);
    for (int n = n_start; n > nterms; --n) {
        const TD nz = static_cast<double>(n) * inv_mx;
        dn = nz - cinv(dn + nz);
    }
    d[static_cast<size_t>(nterms)] = dn;
    for (int n = nterms; n >= 2; --n) {
        const TD nz = static_cast<double>(n) * inv_mx;
        dn = nz - cinv(dn + nz);
        d[static_cast<size_t>(n - 1)] = dn;
    }
}

// ξ_n(x) = ψ_n − iχ_n = x h_n^(1)(x) (B&H §4.8, exp(−iωt) convention), upward one n at a
// time: from ψ_n (psi_downward) and χ_n = −x y_n by upward recurrence (the dominant
// solution, stable upward). For Im x > kXiDirectImX that difference would cancel (|ψ|, |χ| ~
// e^(Im x) while |ξ| ~ e^(−Im x)), so ξ_n is then run upward itself from ξ_{−1} = e^(ix),
// ξ_0 = −i e^(ix). Not always: for small |x| the real part of an upward ξ inherits the
// cancellation of upward ψ_1 = sin x/x − cos x, which ruins Re a_n ≈ |a_n|² and hence Q_ext
// of tiny non-absorbing spheres.
template <typename TX>
class XiUpward {
public:
    explicit XiUpward(TX x)
        : inv_x_(cinv(x)),
          direct_(to_complex(x).imag() > kXiDirectImX),
          chi_prev_(-std::sin(x)),  // χ_{−1}
          chi_(std::cos(x)) {       // χ_0
        if (direct_) {
            xi_prev_ = std::exp(Complex(0.0, 1.0) * to_complex(x));
            xi_ = Complex(0.0, -1.0) * xi_prev_;
        }
    }

    // Advances from n − 1 to n (n = 1, 2, …): ξ_n and ξ_{n−1}, given ψ_n and ψ_{n−1}.
    void step(int n, TX psi_n, TX psi_nm1, Complex* xi_n, Complex* xi_nm1) {
        if (direct_) {
            *xi_n = to_complex(static_cast<double>(2 * n - 1) * inv_x_) * xi_ - xi_prev_;
            xi_prev_ = xi_;
            xi_ = *xi_n;
            *xi_nm1 = xi_prev_;
        } else {
            const TX chi_n = static_cast<double>(2 * n - 1) * inv_x_ * chi_ - chi_prev_;
            chi_prev_ = chi_;
            chi_ = chi_n;
            *xi_n = to_complex(psi_n) - Complex(0.0, 1.0) * to_complex(chi_n);
            *xi_nm1 = to_complex(psi_nm1) - Complex(0.0, 1.0) * to_complex(chi_prev_);
        }
    }

private:
    TX inv_x_;
    bool direct_;
    TX chi_prev_, chi_;
    Complex xi_prev_{0.0, 0.0}, xi_{0.0, 0.0};
};

// a_n and b_n (B&H eq. 4.88, with the derivatives written through D_n(mx) as in Wiscombe
// 1980 eqs. 16a–b): a_n = ((D_n/m + n/x) ψ_n − ψ_{n−1}) / ((D_n/m + n/x) ξ_n − ξ_{n−1}), and
// b_n the same with m D_n in place of D_n/m.
template <typename TM, typename TX, typename TD>
void coefficients(int n,
                  TD dn,
                  TM m,
                  TM inv_m,
                  TX inv_x,
                  TX psi_n,
                  TX psi_nm1,
                  Complex xi_n,
                  Complex xi_nm1,
                  Complex* an,
                  Complex* bn) {
    const TD nx = TD(static_cast<double>(n) * inv_x);
    const TD da = dn * TD(inv_m) + nx;
    const TD db = TD(m) * dn + nx;
    *an = cdiv(to_complex(da * TD(psi_n) - TD(psi_nm1)), to_complex(da) * xi_n - xi_nm1);
    *bn = cdiv(to_complex(db * TD(psi_n) - TD(psi_nm1)), to_complex(db) * xi_n - xi_nm1);
}

// a_n, b_n for n = 1..N and the series sums, for m of type TM and x of type TX (double or
// Complex), so that the common real-x / real-m cases run on real arithmetic: D_n(mx)
// downward, ψ_n(x) downward, then ξ_n(x), the coefficients and the sums upward in one pass.
template <typename TM, typename TX>
Sums solve_impl(TM m,
                TX x,
                int nterms,
                std::vector<Complex>& a,
                std::vector<Complex>& b,
                std::vector<TD_of<TM, TX>>& d,
                std::vector<TX>& psi) {
    using TD = TD_of<TM, TX>;
    log_derivative_downward(TD(m) * TD(x), nterms, d);
    psi_downward(x, nterms, psi);

    a.resize(static_cast<size_t>(nterms));
    b.resize(static_cast<size_t>(nterms));
    const TX inv_x = cinv(x);
    const TM inv_m = cinv(m);
    XiUpward<TX> xi(x);
    Sums s;
    Complex a_prev{0.0, 0.0}, b_prev{0.0, 0.0};
    for (int n = 1; n <= nterms; ++n) {
        const TX psi_n = psi[static_cast<size_t>(n)];
        const TX psi_nm1 = psi[static_cast<size_t>(n - 1)];
        Complex xi_n, xi_nm1;
        xi.step(n, psi_n, psi_nm1, &xi_n, &xi_nm1);
        Complex an, bn;
        coefficients(
            n, d[static_cast<size_t>(n)], m, inv_m, inv_x, psi_n, psi_nm1, xi_n, xi_nm1, &an, &bn);
        a[static_cast<size_t>(n - 1)] = an;
        b[static_cast<size_t>(n - 1)] = bn;
        s.add(n, an, bn, a_prev, b_prev);
        a_prev = an;
        b_prev = bn;
    }
    return s;
}

Result<void> check_inputs(Complex m, Complex x) {
    auto bad = [&](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "Mie sphere m = " + fmt(m) + ", x = " + fmt(x) + ": " + what);
    };
    if (!std::isfinite(m.real()) || !std::isfinite(m.imag())) {
        return bad("relative index is not finite");
    }
    if (!std::isfinite(x.real()) || !std::isfinite(x.imag())) {
        return bad("size parameter is not finite");
    }
    if (m == Complex(0.0, 0.0)) {
        return bad("relative index is zero");
    }
    const double ax = std::abs(x);
    if (ax < kMinSizeParameter) {
        return bad("|x| is below the supported minimum 1e-8 (use the Rayleigh limit)");
    }
    if (ax > kMaxSizeParameter) {
        return bad("|x| exceeds the supported maximum 1e6 (cost and memory grow as |x|)");
    }
    if (x.real() <= 0.0) {
        return bad("Re x must be > 0");
    }
    if (x.imag() < 0.0) {
        return bad("Im x < 0 (host with gain; absorbing hosts have Im n_med ≥ 0)");
    }
    if (x.imag() > kMaxImX) {
        return bad(
            "Im x exceeds 20 (the host absorbs e^-40 across the sphere; Frisvad's far-field "
            "formulas lose meaning)");
    }
    const Complex mx = m * x;
    // Relative slack: m = n_p/n_med times x = k r rounds Im(mx) of a real n_p to ±1e-17|mx|.
    if (mx.imag() < -1e-12 * std::abs(mx)) {
        return bad("Im(m x) < 0 (particle with gain; absorbing particles have Im n_p ≥ 0)");
    }
    if (std::abs(mx) > kMaxMx) {
        return bad("|m x| exceeds the supported maximum 2e7");
    }
    return {};
}

// e^(−α)/γ of Frisvad's absorbing-host C_s (§3), γ = 2(1 + (α − 1)e^α)/α². Written as
// α² e^(−2α) / (2(e^(−α) + α − 1)) so that it does not overflow for large α, and as the
// series e^(−α) / (1 + 2α/3 + α²/4 + α³/15) below α = 1e-2, where 1 + (α − 1)e^α ≈ α²/2
// cancels.
double host_attenuation(double alpha) {
    if (alpha <= 0.0) {
        return 1.0;
    }
    if (alpha < 1e-2) {
        return std::exp(-alpha) / (1.0 + alpha * (2.0 / 3.0 + alpha * (0.25 + alpha / 15.0)));
    }
    return alpha * alpha * std::exp(-2.0 * alpha) / (2.0 * (std::exp(-alpha) + alpha - 1.0));
}

}  // namespace

int number_of_terms(double abs_x) {
    // Frisvad et al. 2007 §4: N = ⌈|x| + 4.3 |x|^(1/3) + 1⌉.
    return std::max(1, static_cast<int>(std::ceil(abs_x + 4.3 * std::cbrt(abs_x) + 1.0)));
}

Result<void> MieSolver::solve(Complex m, Complex x) {
    a_.clear();
    b_.clear();
    sca_sum_ = 0.0;
    if (auto ok = check_inputs(m, x); !ok.ok()) {
        return ok;
    }
    m_ = m;
    x_ = x;
    const int n = number_of_terms(std::abs(x));
    const bool real_m = m.imag() == 0.0;
    const bool real_x = x.imag() == 0.0;
    Sums s;
    if (real_x && real_m) {
        s = solve_impl(m.real(), x.real(), n, a_, b_, d_r_, psi_r_);
    } else if (real_x) {
        s = solve_impl(m, x.real(), n, a_, b_, d_c_, psi_r_);
    } else {
        s = solve_impl(m, x, n, a_, b_, d_c_, psi_c_);
    }
    const bool finite = std::isfinite(s.ext.real()) && std::isfinite(s.ext.imag()) &&
                        std::isfinite(s.sca) && std::isfinite(s.back.real()) &&
                        std::isfinite(s.back.imag()) && std::isfinite(s.asym);
    if (!finite) {
        a_.clear();
        b_.clear();
        return make_error(ErrorCode::kInternal,
                          "",
                          "Mie sphere m = " + fmt(m) + ", x = " + fmt(x) +
                              ": series did not stay finite (please report)");
    }
    sca_sum_ = s.sca;
    ext_sum_ = s.ext;
    back_sum_ = s.back;
    asym_sum_ = s.asym;
    return {};
}

SphereResult MieSolver::efficiencies() const {
    SphereResult r;
    r.x = x_;
    r.m = m_;
    r.n_terms = n_terms();
    if (a_.empty()) {
        return r;
    }
    const double ax2 = norm2(x_);
    // Q_ext = Re(2/x² Σ(2n+1)(a_n+b_n)) (Frisvad's C_t over π r²; B&H eq. 4.62 for real x).
    r.q_ext = (2.0 * cdiv(ext_sum_, x_ * x_)).real();
    // Q_sca = 2/|x|² e^(−α)/γ Σ(2n+1)(|a_n|²+|b_n|²) (Frisvad's C_s; B&H eq. 4.61).
    r.q_sca = 2.0 / ax2 * host_attenuation(2.0 * x_.imag()) * sca_sum_;
    // A real index in a real host cannot absorb: report exactly 0 rather than rounding noise.
    r.q_abs = (m_.imag() == 0.0 && x_.imag() == 0.0) ? 0.0 : r.q_ext - r.q_sca;
    r.q_back = norm2(back_sum_) / ax2;
    r.g = sca_sum_ > 0.0 ? 2.0 * asym_sum_ / sca_sum_ : 0.0;
    return r;
}

Amplitude MieSolver::amplitude(double cos_theta) const {
    const double mu = std::clamp(cos_theta, -1.0, 1.0);
    Amplitude out;
    out.theta_deg = std::acos(mu) * (180.0 / M_PI);
    // π_n, τ_n upward (B&H eqs. 4.47): π_0 = 0, π_1 = 1,
    // π_n = (2n−1)/(n−1) μ π_{n−1} − n/(n−1) π_{n−2}, τ_n = n μ π_n − (n+1) π_{n−1}.
    double pi_prev = 0.0, pi = 1.0;
    Complex s1{0.0, 0.0}, s2{0.0, 0.0};
    const int nt = n_terms();
    for (int n = 1; n <= nt; ++n) {
        const double dn = n;
        const double tau = dn * mu * pi - (dn + 1.0) * pi_prev;
        const double c = (2.0 * dn + 1.0) / (dn * (dn + 1.0));
        const Complex an = a_[static_cast<size_t>(n - 1)];
        const Complex bn = b_[static_cast<size_t>(n - 1)];
        s1 += c * (an * pi + bn * tau);
        s2 += c * (an * tau + bn * pi);
        const double pi_next = ((2.0 * dn + 1.0) * mu * pi - (dn + 1.0) * pi_prev) / dn;
        pi_prev = pi;
        pi = pi_next;
    }
    out.s1 = s1;
    out.s2 = s2;
    return out;
}

double MieSolver::phase(double cos_theta) const {
    if (sca_sum_ <= 0.0) {
        return 1.0 / (4.0 * M_PI);
    }
    const Amplitude s = amplitude(cos_theta);
    return (norm2(s.s1) + norm2(s.s2)) / (4.0 * M_PI * sca_sum_);
}

void MieSolver::phase(std::span<const double> cos_theta, std::span<double> out) const {
    HDR_CHECK(cos_theta.size() == out.size()) << "phase(): size mismatch";
    for (size_t i = 0; i < cos_theta.size(); ++i) {
        out[i] = phase(cos_theta[i]);
    }
}

std::string SphereResult::to_string() const {
    std::ostringstream os;
    os.precision(9);
    os << "SphereResult{m=" << fmt(m) << ", x=" << fmt(x) << ", N=" << n_terms << ", qext=" << q_ext
       << ", qsca=" << q_sca << ", qabs=" << q_abs << ", qback=" << q_back << ", g=" << g << ", "
       << amplitudes.size() << " angles}";
    return os.str();
}

Result<void> PhysicalSphere::validate() const {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "", what);
    };
    if (!(std::isfinite(radius_um) && radius_um > 0.0)) {
        return bad("radius " + fmt_real(radius_um) + " µm: must be finite and > 0");
    }
    if (!(std::isfinite(wavelength_um) && wavelength_um > 0.0)) {
        return bad("wavelength " + fmt_real(wavelength_um) + " µm: must be finite and > 0");
    }
    for (const auto& [name, n] : {std::pair{"medium", n_medium}, {"particle", n_particle}}) {
        if (!std::isfinite(n.real()) || !std::isfinite(n.imag())) {
            return bad(std::string(name) + " index " + fmt(n) + ": not finite");
        }
        if (n.real() <= 0.0) {
            return bad(std::string(name) + " index " + fmt(n) + ": real part must be > 0");
        }
        if (n.imag() < 0.0) {
            return bad(std::string(name) + " index " + fmt(n) +
                       ": imaginary part < 0 (convention m = n + iκ, κ ≥ 0 absorbing)");
        }
    }
    return {};
}

Complex PhysicalSphere::size_parameter() const {
    return 2.0 * M_PI * radius_um * n_medium / wavelength_um;
}

Complex PhysicalSphere::relative_index() const {
    return cdiv(n_particle, n_medium);
}

namespace {
void add_amplitudes(const MieSolver& solver, std::span<const double> angles_deg, SphereResult& r) {
    r.amplitudes.reserve(angles_deg.size());
    for (double deg : angles_deg) {
        Amplitude a = solver.amplitude(std::cos(deg * (M_PI / 180.0)));
        a.theta_deg = deg;
        r.amplitudes.push_back(a);
    }
}

Result<void> check_angles(std::span<const double> angles_deg) {
    for (double deg : angles_deg) {
        if (!(deg >= 0.0 && deg <= 180.0)) {
            return make_error(
                ErrorCode::kInvalidArgument,
                "",
                "scattering angle " + fmt_real(deg) + " degrees: must be in [0, 180]");
        }
    }
    return {};
}
}  // namespace

Result<SphereResult> compute_sphere(Complex m, Complex x, std::span<const double> angles_deg) {
    HDR_RETURN_IF_ERROR(check_angles(angles_deg));
    MieSolver solver;
    HDR_RETURN_IF_ERROR(solver.solve(m, x));
    SphereResult r = solver.efficiencies();
    add_amplitudes(solver, angles_deg, r);
    return r;
}

Result<PhysicalResult> compute_sphere(const PhysicalSphere& sphere,
                                      std::span<const double> angles_deg) {
    HDR_RETURN_IF_ERROR(sphere.validate());
    HDR_RETURN_IF_ERROR(check_angles(angles_deg));
    MieSolver solver;
    if (auto ok = solver.solve(sphere.relative_index(), sphere.size_parameter()); !ok.ok()) {
        return ok.error().with_context("radius " + fmt_real(sphere.radius_um) + " µm, wavelength " +
                                       fmt_real(sphere.wavelength_um) + " µm");
    }
    PhysicalResult r;
    r.sphere = solver.efficiencies();
    add_amplitudes(solver, angles_deg, r.sphere);
    const double geo = M_PI * sphere.radius_um * sphere.radius_um;
    r.c_ext = r.sphere.q_ext * geo;
    r.c_sca = r.sphere.q_sca * geo;
    r.c_abs = r.sphere.q_abs * geo;
    r.c_back = r.sphere.q_back * geo;
    return r;
}

}  // namespace hdr::mie
