// SPDX-License-Identifier: MIT
// libhdr.mie.sphere / sphere_physical (hdr/mie/sphere.h) and libhdr.media.milk / water / ice
// (hdr/media).

#include <cmath>
#include <complex>

#include <pybind11/complex.h>

#include "hdr/media/ice.h"
#include "hdr/media/milk.h"
#include "hdr/media/natural_water.h"
#include "hdr/media/optical_properties.h"
#include "hdr/mie/sphere.h"

#include "common.h"
#include "media_dict.h"

namespace hdr::python {
namespace {

using Complex = std::complex<double>;

const char* const kSphereDoc = R"(sphere(m, x, angles=None)
--

Lorenz-Mie scattering by a homogeneous sphere of relative refractive index ``m`` and size
parameter ``x`` = 2 pi r n_medium / lambda (hdr::mie::compute_sphere; Bohren & Huffman 1983).

Sign convention: exp(-i omega t), so an absorbing index is m = n + 1j*k with k >= 0 (Bohren &
Huffman). Codes with exp(+i omega t) (MIEV0, miepython: m = n - 1j*k) give the complex
conjugates of S1 and S2; efficiencies and g agree. A complex ``x`` is an absorbing host
(Frisvad et al. 2007).

``x`` may be a number or a 1-D array (a size sweep): every value is then an array over x.
``angles``: scattering angles in degrees, [0, 180].

Returns a dict: "x", "m", "n_terms", "q_ext", "q_sca", "q_abs", "q_back", "g" (asymmetry
parameter), and with angles: "angles", "s1", "s2" (complex amplitudes, B&H eq. 4.74) and "phase"
(the phase function p(theta), sr^-1, normalised so that its integral over the sphere is 1),
each of shape (len(angles),) or (len(x), len(angles)). ValueError outside the solver's limits
(|x| in [1e-8, 1e6], |m x| <= 2e7, Im x <= 20).)";

const char* const kPhysicalDoc =
    R"(sphere_physical(n_particle, radius_um, wavelength_um, n_medium=1.0, angles=None)
--

``sphere`` for a physical sphere: particle and host indices ``n_particle`` and ``n_medium``
(n + 1j*k, k >= 0), ``radius_um`` and the vacuum wavelength ``wavelength_um`` in micrometres;
``angles`` as for sphere. Adds the cross sections "c_ext", "c_sca", "c_abs", "c_back"
in um^2 to sphere's keys.)";

const char* const kMediaNote = R"(
wavelengths  None (375 to 775 nm in 25 nm steps) or an evenly spaced sequence of wavelengths in
             nm within [375, 775]. RGB averages need the grid to cover 450-650 nm (else NaN).
phase_tables also compute a Mie phase table per wavelength ("phase_theta", "phase").
threads      0 = all cores. progress: callable(fraction).

Returns a dict of NumPy arrays over the wavelengths: "wavelengths_nm", "sigma_s_per_mm",
"sigma_a_per_mm", "sigma_t_per_mm", "g", "bulk_index" (complex), "host_absorption_per_mm", and
"rgb" (Rec.709 averages of sigma_s/sigma_a/sigma_t/g), "rgb_floored", "species" (per particle
type), "composition", "max_rel_error_estimate". ValueError names a parameter outside its range.
The GIL is released; Ctrl-C is raised when the computation returns. Pass the dict to
libhdr.render(medium=...).)";

py::object complex_or_real(Complex z) {
    if (z.imag() == 0.0) {
        return py::float_(z.real());
    }
    return py::cast(z);
}

std::vector<double> angles_from(const py::handle& angles) {
    return angles.is_none() ? std::vector<double>{} : to_doubles(angles, "angles");
}

/// One sphere's results into the arrays of a sweep (index i) or a scalar dict.
struct SphereColumns {
    std::vector<Complex> x, m;
    std::vector<int> n_terms;
    std::vector<double> q_ext, q_sca, q_abs, q_back, g;
    std::vector<Complex> s1, s2;  // row-major (sphere, angle)
    std::vector<double> phase;

    void add(const mie::SphereResult& r, const std::vector<double>& angles) {
        x.push_back(r.x);
        m.push_back(r.m);
        n_terms.push_back(r.n_terms);
        q_ext.push_back(r.q_ext);
        q_sca.push_back(r.q_sca);
        q_abs.push_back(r.q_abs);
        q_back.push_back(r.q_back);
        g.push_back(r.g);
        for (const mie::Amplitude& a : r.amplitudes) {
            s1.push_back(a.s1);
            s2.push_back(a.s2);
        }
        if (!angles.empty()) {
            // p(θ) from the solver (sphere.h: normalised by the far-field scattering sum).
            mie::MieSolver solver;
            if (solver.solve(r.m, r.x).ok()) {
                for (double deg : angles) {
                    phase.push_back(solver.phase(std::cos(deg * (M_PI / 180.0))));
                }
            }
        }
    }
};

template <typename T>
py::array column(const std::vector<T>& v, bool scalar) {
    if (scalar) {
        return py::array(py::dtype::of<T>(), std::vector<py::ssize_t>{}, v.data());
    }
    return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::dict sphere_dict(const SphereColumns& c,
                     const std::vector<double>& angles,
                     bool scalar,
                     bool any_complex_x) {
    py::dict d;
    if (scalar) {
        d["x"] = complex_or_real(c.x[0]);
        d["m"] = py::cast(c.m[0]);
        d["n_terms"] = c.n_terms[0];
        d["q_ext"] = c.q_ext[0];
        d["q_sca"] = c.q_sca[0];
        d["q_abs"] = c.q_abs[0];
        d["q_back"] = c.q_back[0];
        d["g"] = c.g[0];
    } else {
        if (any_complex_x) {
            d["x"] = column(c.x, false);
        } else {
            std::vector<double> xr;
            for (Complex z : c.x) {
                xr.push_back(z.real());
            }
            d["x"] = column(xr, false);
        }
        d["m"] = py::cast(c.m.empty() ? Complex{} : c.m[0]);
        d["n_terms"] = column(c.n_terms, false);
        d["q_ext"] = column(c.q_ext, false);
        d["q_sca"] = column(c.q_sca, false);
        d["q_abs"] = column(c.q_abs, false);
        d["q_back"] = column(c.q_back, false);
        d["g"] = column(c.g, false);
    }
    if (!angles.empty()) {
        const auto n = static_cast<py::ssize_t>(angles.size());
        const auto rows = static_cast<py::ssize_t>(c.x.size());
        std::vector<py::ssize_t> shape =
            scalar ? std::vector<py::ssize_t>{n} : std::vector<py::ssize_t>{rows, n};
        d["angles"] = to_array(angles);
        d["s1"] = py::array_t<Complex>(shape, c.s1.data());
        d["s2"] = py::array_t<Complex>(shape, c.s2.data());
        d["phase"] = py::array_t<double>(shape, c.phase.data());
    }
    return d;
}

/// MediumOptions from the shared keyword arguments.
media::MediumOptions medium_options(const py::handle& wavelengths, bool phase_tables, int threads) {
    media::MediumOptions o;
    o.phase_tables = phase_tables;
    o.threads = threads;
    if (!wavelengths.is_none()) {
        const std::vector<double> w = to_doubles(wavelengths, "wavelengths");
        if (w.empty()) {
            value_error("wavelengths: give at least one wavelength (nm)");
        }
        o.first_nm = w.front();
        o.last_nm = w.back();
        o.step_nm =
            w.size() > 1 ? (w.back() - w.front()) / static_cast<double>(w.size() - 1) : 25.0;
        for (size_t i = 0; i < w.size(); ++i) {
            if (std::abs(w[i] - (o.first_nm + static_cast<double>(i) * o.step_nm)) >
                1e-6 * std::max(1.0, std::abs(o.step_nm))) {
                value_error(
                    "wavelengths: expected evenly spaced increasing wavelengths (nm), "
                    "e.g. numpy.arange(400, 701, 10); element " +
                    std::to_string(i) + " breaks the spacing");
            }
        }
        if (w.size() > 1 && !(o.step_nm > 0)) {
            value_error("wavelengths: expected increasing wavelengths (nm)");
        }
    }
    unwrap(o.validate());
    return o;
}

py::dict run_medium(const std::function<Result<media::OpticalProperties>(const ProgressFn&)>& f,
                    const py::handle& progress_obj,
                    py::dict composition) {
    Progress progress(progress_obj);
    auto r = run_released([&] { return f(progress.fn()); });
    progress.rethrow();
    py::dict d = properties_to_dict(unwrap(std::move(r)));
    d["composition"] = composition;
    return d;
}

}  // namespace

void register_mie(py::module_& mie) {
    mie.def(
        "sphere",
        [](Complex m, const py::handle& x_obj, const py::handle& angles_obj) {
            const std::vector<double> angles = angles_from(angles_obj);
            // A number (Python or NumPy scalar, 0-d array) or a 1-D sequence (a sweep).
            auto xa =
                py::array_t<Complex, py::array::c_style | py::array::forcecast>::ensure(x_obj);
            if (!xa || xa.ndim() > 1) {
                PyErr_Clear();
                type_error("x: expected a number or a 1-D sequence of size parameters");
            }
            const bool scalar = xa.ndim() == 0;
            const std::vector<Complex> xs(xa.data(), xa.data() + xa.size());
            bool any_complex = false;
            for (Complex z : xs) {
                any_complex = any_complex || z.imag() != 0.0;
            }
            SphereColumns cols;
            std::optional<Error> failure;
            size_t failed_at = 0;
            {
                py::gil_scoped_release release;
                for (size_t i = 0; i < xs.size(); ++i) {
                    Result<mie::SphereResult> r = mie::compute_sphere(m, xs[i], angles);
                    if (!r.ok()) {
                        failure = r.error();
                        failed_at = i;
                        break;
                    }
                    cols.add(*r, angles);
                }
            }
            if (failure) {
                throw_error(scalar ? *failure
                                   : failure->with_context("x[" + std::to_string(failed_at) + "]"));
            }
            return sphere_dict(cols, angles, scalar, any_complex);
        },
        py::arg("m"),
        py::arg("x"),
        py::arg("angles") = py::none(),
        kSphereDoc);

    mie.def(
        "sphere_physical",
        [](Complex n_particle,
           double radius_um,
           double wavelength_um,
           Complex n_medium,
           const py::handle& angles_obj) {
            const std::vector<double> angles = angles_from(angles_obj);
            mie::PhysicalSphere s;
            s.n_particle = n_particle;
            s.n_medium = n_medium;
            s.radius_um = radius_um;
            s.wavelength_um = wavelength_um;
            mie::PhysicalResult r =
                unwrap(run_released([&] { return mie::compute_sphere(s, angles); }));
            SphereColumns cols;
            cols.add(r.sphere, angles);
            py::dict d = sphere_dict(cols, angles, true, r.sphere.x.imag() != 0.0);
            d["c_ext"] = r.c_ext;
            d["c_sca"] = r.c_sca;
            d["c_abs"] = r.c_abs;
            d["c_back"] = r.c_back;
            return d;
        },
        py::arg("n_particle"),
        py::arg("radius_um"),
        py::arg("wavelength_um"),
        py::arg("n_medium") = Complex{1.0, 0.0},
        py::arg("angles") = py::none(),
        kPhysicalDoc);
}

void register_media(py::module_& media) {
    media.def(
        "milk",
        [](double fat,
           double protein,
           std::optional<double> homogenization_mpa,
           double riboflavin,
           const py::handle& wavelengths,
           bool phase_tables,
           int threads,
           const py::handle& progress) {
            media::MilkParams p;
            p.fat_weight_percent = fat;
            p.protein_weight_percent = protein;
            p.homogenization_mpa = homogenization_mpa;
            p.riboflavin_mg_per_100g = riboflavin;
            const media::MediumOptions o = medium_options(wavelengths, phase_tables, threads);
            const media::MilkComposition c = unwrap(media::milk_composition(p));
            py::dict comp;
            comp["fat_volume_fraction"] = c.fat_volume_fraction;
            comp["casein_volume_fraction"] = c.casein_volume_fraction;
            comp["fat_r_vs_um"] = c.fat_r_vs_um;
            comp["fat_c_s_um"] = c.fat_c_s_um;
            comp["riboflavin_molar"] = c.riboflavin_molar;
            return run_medium([&](const ProgressFn& pf) { return media::compute_milk(p, o, pf); },
                              progress,
                              comp);
        },
        py::kw_only(),
        py::arg("fat") = 3.5,
        py::arg("protein") = 3.4,
        py::arg("homogenization_mpa") = py::none(),
        py::arg("riboflavin_mg_per_100g") = 0.17,
        py::arg("wavelengths") = py::none(),
        py::arg("phase_tables") = false,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        (std::string(
             R"(milk(*, fat=3.5, protein=3.4, homogenization_mpa=None, riboflavin_mg_per_100g=0.17, wavelengths=None, phase_tables=False, threads=0, progress=None)
--

Cow's milk as a participating medium from its composition (Frisvad, Christensen & Jensen,
ACM TOG 2007, section 6; hdr::media::compute_milk): ``fat`` and ``protein`` in weight-%,
``homogenization_mpa`` the homogenisation pressure in MPa, [0, 50] (0 = unhomogenised; None =
Frisvad's default fat sizes), ``riboflavin_mg_per_100g`` the dissolved riboflavin.)") +
         kMediaNote)
            .c_str());

    media.def(
        "water",
        [](double salinity_ppt,
           double temperature_c,
           double minerals,
           double algae,
           double chlorophyll_kg_m3,
           const py::handle& wavelengths,
           bool phase_tables,
           int threads,
           const py::handle& progress) {
            media::WaterParams p;
            p.salinity_ppt = salinity_ppt;
            p.temperature_c = temperature_c;
            p.mineral_volume_fraction = minerals;
            p.algae_volume_fraction = algae;
            p.algae_chlorophyll_kg_m3 = chlorophyll_kg_m3;
            const media::MediumOptions o = medium_options(wavelengths, phase_tables, threads);
            unwrap(p.validate());
            return run_medium([&](const ProgressFn& pf) { return media::compute_water(p, o, pf); },
                              progress,
                              py::dict());
        },
        py::kw_only(),
        py::arg("salinity_ppt") = 35.0,
        py::arg("temperature_c") = 20.0,
        py::arg("minerals") = 0.0,
        py::arg("algae") = 0.0,
        py::arg("chlorophyll_kg_m3") = 3.0,
        py::arg("wavelengths") = py::none(),
        py::arg("phase_tables") = false,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        (std::string(
             R"(water(*, salinity_ppt=35.0, temperature_c=20.0, minerals=0.0, algae=0.0, chlorophyll_kg_m3=3.0, wavelengths=None, phase_tables=False, threads=0, progress=None)
--

Natural water (hdr::media::compute_water): a saline host (Quan & Fry 1995; ``salinity_ppt``
in [0, 40] per mille, ``temperature_c`` in [0, 30] C) with ``minerals`` and ``algae`` particles
given as volume fractions (power-law sizes), algae absorbing through their intracellular
chlorophyll a, ``chlorophyll_kg_m3``.)") +
         kMediaNote)
            .c_str());

    media.def(
        "ice",
        [](double temperature_c,
           double salinity_ppt,
           double density_g_cm3,
           const py::handle& wavelengths,
           bool phase_tables,
           int threads,
           const py::handle& progress) {
            media::IceParams p;
            p.temperature_c = temperature_c;
            p.salinity_ppt = salinity_ppt;
            p.density_g_cm3 = density_g_cm3;
            const media::MediumOptions o = medium_options(wavelengths, phase_tables, threads);
            const media::IceComposition c = unwrap(media::ice_composition(p));
            py::dict comp;
            comp["brine_volume_fraction"] = c.brine_volume_fraction;
            comp["air_volume_fraction"] = c.air_volume_fraction;
            comp["pure_ice_density"] = c.pure_ice_density;
            comp["brine_salinity_ppt"] = c.brine_salinity_ppt;
            return run_medium(
                [&](const ProgressFn& pf) { return media::compute_ice(p, o, pf); }, progress, comp);
        },
        py::kw_only(),
        py::arg("temperature_c") = -5.0,
        py::arg("salinity_ppt") = 4.0,
        py::arg("density_g_cm3") = 0.9,
        py::arg("wavelengths") = py::none(),
        py::arg("phase_tables") = false,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        (std::string(
             R"(ice(*, temperature_c=-5.0, salinity_ppt=4.0, density_g_cm3=0.9, wavelengths=None, phase_tables=False, threads=0, progress=None)
--

Sea or fresh ice (hdr::media::compute_ice): a pure-ice host with air bubbles and brine whose
volume fractions follow from ``temperature_c`` (C, [-30, -0.5]), the bulk salinity
``salinity_ppt`` (per mille) and the bulk density ``density_g_cm3`` by Cox & Weeks 1983.)") +
         kMediaNote)
            .c_str());
}

}  // namespace hdr::python
