// SPDX-License-Identifier: MIT
#include "media_dict.h"

#include <complex>
#include <string>
#include <vector>

#include <pybind11/complex.h>

#include "hdr/mie/phase_table.h"

namespace hdr::python {
namespace {

py::array_t<double> triple(const std::array<double, 3>& v) {
    return to_array(std::vector<double>(v.begin(), v.end()));
}

std::vector<double> doubles_at(const py::dict& d, const char* key) {
    if (!d.contains(key)) {
        value_error(std::string("medium: the dict has no '") + key + "'");
    }
    return to_doubles(d[key], key);
}

}  // namespace

py::dict properties_to_dict(const media::OpticalProperties& p) {
    py::dict d;
    d["medium"] = p.medium;
    d["wavelengths_nm"] = to_array(p.wavelengths_nm);
    d["sigma_s_per_mm"] = to_array(p.sigma_s_per_mm);
    d["sigma_a_per_mm"] = to_array(p.sigma_a_per_mm);
    d["sigma_t_per_mm"] = to_array(p.sigma_t_per_mm);
    d["g"] = to_array(p.g);
    d["bulk_index"] = py::array_t<std::complex<double>>(
        static_cast<py::ssize_t>(p.bulk_index.size()), p.bulk_index.data());
    d["host_absorption_per_mm"] = to_array(p.host_absorption_per_mm);
    py::dict rgb;
    rgb["sigma_s_per_mm"] = triple(p.rgb_sigma_s);
    rgb["sigma_a_per_mm"] = triple(p.rgb_sigma_a);
    rgb["sigma_t_per_mm"] = triple(p.rgb_sigma_t);
    rgb["g"] = triple(p.rgb_g);
    d["rgb"] = rgb;
    d["rgb_floored"] = p.rgb_floored;
    d["max_rel_error_estimate"] = p.max_rel_error_estimate;

    // Species: one dict per particle type, each value an array over the wavelengths.
    py::dict species;
    std::vector<std::string> names;
    for (const auto& per_wl : p.species) {
        for (const auto& s : per_wl) {
            if (std::find(names.begin(), names.end(), s.name) == names.end()) {
                names.push_back(s.name);
            }
        }
    }
    for (const std::string& name : names) {
        std::vector<double> ss, st, g, nd, vf;
        for (const auto& per_wl : p.species) {
            const mie::SpeciesProperties* found = nullptr;
            for (const auto& s : per_wl) {
                if (s.name == name) {
                    found = &s;
                }
            }
            ss.push_back(found ? found->sigma_s : 0.0);
            st.push_back(found ? found->sigma_t : 0.0);
            g.push_back(found ? found->g : 0.0);
            nd.push_back(found ? found->number_density : 0.0);
            vf.push_back(found ? found->volume_fraction : 0.0);
        }
        py::dict sd;
        sd["sigma_s_per_mm"] = to_array(ss);
        sd["sigma_t_per_mm"] = to_array(st);
        sd["g"] = to_array(g);
        sd["number_density_per_um3"] = to_array(nd);
        sd["volume_fraction"] = to_array(vf);
        species[py::str(name)] = sd;
    }
    d["species"] = species;

    if (!p.phase.empty()) {
        const auto theta = p.phase[0].theta();
        d["phase_theta"] = to_array(std::vector<double>(theta.begin(), theta.end()));
        py::array_t<double> table(
            {static_cast<py::ssize_t>(p.phase.size()), static_cast<py::ssize_t>(theta.size())});
        auto t = table.mutable_unchecked<2>();
        for (size_t i = 0; i < p.phase.size(); ++i) {
            const auto values = p.phase[i].values();
            if (values.size() != theta.size()) {
                value_error("phase tables of different sizes");  // never: one grid per call
            }
            for (size_t j = 0; j < values.size(); ++j) {
                t(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = values[j];
            }
        }
        d["phase"] = table;
    }
    return d;
}

std::shared_ptr<const render::Medium> medium_from_dict(const py::dict& d, float* ior) {
    media::OpticalProperties p;
    p.medium = d.contains("medium") ? py::str(d["medium"]).cast<std::string>() : "medium";
    if (!d.contains("wavelengths_nm")) {
        // A grey Henyey-Greenstein medium from three numbers (hdr-render --medium hg).
        for (const char* key : {"sigma_s_per_mm", "sigma_a_per_mm", "g"}) {
            if (!d.contains(key)) {
                value_error(std::string("medium: a dict without 'wavelengths_nm' needs "
                                        "'sigma_s_per_mm', 'sigma_a_per_mm' and 'g'; no '") +
                            key + "'");
            }
        }
        auto m = render::Medium::create_hg({550.0f},
                                           {d["sigma_s_per_mm"].cast<float>()},
                                           {d["sigma_a_per_mm"].cast<float>()},
                                           {d["g"].cast<float>()});
        *ior = 1.33f;
        return std::make_shared<const render::Medium>(unwrap(std::move(m)));
    }
    p.wavelengths_nm = doubles_at(d, "wavelengths_nm");
    p.sigma_s_per_mm = doubles_at(d, "sigma_s_per_mm");
    p.sigma_a_per_mm = doubles_at(d, "sigma_a_per_mm");
    p.g = doubles_at(d, "g");
    const size_t n = p.wavelengths_nm.size();
    if (p.sigma_s_per_mm.size() != n || p.sigma_a_per_mm.size() != n || p.g.size() != n) {
        value_error(
            "medium: wavelengths_nm, sigma_s_per_mm, sigma_a_per_mm and g must have the "
            "same length");
    }
    if (d.contains("bulk_index")) {
        auto b =
            py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast>::ensure(
                d["bulk_index"]);
        if (!b || b.ndim() != 1 || static_cast<size_t>(b.size()) != n) {
            PyErr_Clear();
            value_error("medium: bulk_index must be one complex index per wavelength");
        }
        p.bulk_index.assign(b.data(), b.data() + b.size());
    }
    if (d.contains("phase") != d.contains("phase_theta")) {
        value_error("medium: give both 'phase' and 'phase_theta' (Mie tables) or neither (HG)");
    }
    if (d.contains("phase")) {
        const std::vector<double> theta = doubles_at(d, "phase_theta");
        auto t = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["phase"]);
        if (!t || t.ndim() != 2 || static_cast<size_t>(t.shape(0)) != n ||
            static_cast<size_t>(t.shape(1)) != theta.size()) {
            PyErr_Clear();
            value_error("medium: 'phase' must have shape (len(wavelengths_nm), len(phase_theta))");
        }
        for (size_t i = 0; i < n; ++i) {
            const double* row = t.data() + i * theta.size();
            p.phase.push_back(unwrap(mie::PhaseTable::from_samples(
                theta, std::vector<double>(row, row + theta.size()))));
        }
    }
    *ior = p.bulk_index.empty() ? 1.33f : static_cast<float>(p.real_index_near(550));
    return std::make_shared<const render::Medium>(unwrap(render::Medium::from_properties(p)));
}

}  // namespace hdr::python
