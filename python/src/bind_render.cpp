// SPDX-License-Identifier: MIT
// libhdr.render (hdr/render/renderer.h, hdr/render/scene.h, hdr/pipeline/light_probe.h).

#include <atomic>

#include "hdr/media/ice.h"
#include "hdr/media/medium_kind.h"
#include "hdr/media/milk.h"
#include "hdr/media/natural_water.h"
#include "hdr/pipeline/light_probe.h"
#include "hdr/render/light_probe.h"
#include "hdr/render/renderer.h"
#include "hdr/render/scene.h"

#include "common.h"
#include "media_dict.h"

namespace hdr::python {
namespace {

const char* const kRenderDoc =
    R"(render(*, scene="milk-glass", medium="milk", spp=16, size=(256, 256), probe=None, probe_scale=1.0, ior=None, phase=None, similarity=False, glass_wall=None, glass_base=None, glass_ior=None, seed=1, first_sample=0, max_depth=0, refractive_nee=True, single_wavelength=False, threads=0, progress=None, full_output=False)
--

Renders a built-in scene holding a participating medium, lit by a light probe, by spectral
Monte Carlo path tracing (hdr::render::render; what hdr-render does).

scene       "milk-glass", "sphere", "box" or "slab".
medium      "milk", "water" or "ice" (the models' default compositions, computed here), or a
            dict from libhdr.media.milk/water/ice (Mie phase tables when it has "phase", else
            Henyey-Greenstein with its g), or a dict of three numbers sigma_s_per_mm,
            sigma_a_per_mm, g (a grey HG medium).
phase       for a named medium: "mie" (default: Mie phase tables) or "hg".
probe       None (a built-in analytic sky), the path of a probe image, or an (H, W, 3) float32
            array (square: angular map; 2:1: lat-long). probe_scale multiplies its radiance.
ior         the medium's refractive index (default: the model's bulk index at 550 nm; 1.33 for
            a grey medium).
similarity  APPROXIMATION: similarity theory, sigma_s (1 - g) with isotropic scattering.
glass_wall  hold the medium in a glass with this wall thickness, mm (milk-glass: a tumbler; box,
            slab: a tank; the sphere has none): exact nested dielectrics (hdr-render
            --glass-wall). glass_base: its bottom, mm (default 6); glass_ior: its refractive
            index (default 1.5); both only with glass_wall.
spp, size   samples per pixel and (width, height). seed, first_sample: split renders combine
            exactly (see hdr-render --combine). max_depth: events per path (0: unlimited).
refractive_nee, single_wavelength  estimator choices (both unbiased; see hdr-render --help).

Returns the float32 (H, W, 3) linear Rec.709 radiance image, and with full_output=True
``(image, report)`` (paths, vertices, seconds, threads, and "metadata" with the sample count
for libhdr.write). Ctrl-C stops the render within a row of tiles and raises KeyboardInterrupt;
an exception in ``progress`` stops it too and is re-raised.)";

std::shared_ptr<const render::Medium> named_medium(const std::string& name,
                                                   const std::string& phase,
                                                   float* ior) {
    const media::MediumKind kind = unwrap(media::parse_medium_kind(name));
    if (phase != "mie" && phase != "hg") {
        value_error("phase: unknown name '" + phase + "' (valid: mie, hg)");
    }
    media::MediumOptions o;
    o.phase_tables = phase == "mie";
    auto props = run_released([&]() -> Result<media::OpticalProperties> {
        switch (kind) {
            case media::MediumKind::kMilk:
                return media::compute_milk(media::MilkParams{}, o);
            case media::MediumKind::kWater:
                return media::compute_water(media::WaterParams{}, o);
            case media::MediumKind::kIce:
                return media::compute_ice(media::IceParams{}, o);
        }
        return make_error(ErrorCode::kInternal, "", "unknown medium kind");
    });
    const media::OpticalProperties p = unwrap(std::move(props));
    *ior = static_cast<float>(p.real_index_near(550));
    return std::make_shared<const render::Medium>(unwrap(render::Medium::from_properties(p)));
}

std::shared_ptr<const render::LightProbe> make_probe(const py::handle& probe) {
    if (probe.is_none()) {
        return std::make_shared<const render::LightProbe>(render::builtin_sky());
    }
    if (py::isinstance<py::array>(probe)) {
        ImageArg in(probe, "probe");
        auto p = run_released([&] { return render::LightProbe::create(in.get(), "probe"); });
        return std::make_shared<const render::LightProbe>(unwrap(std::move(p)));
    }
    const std::string path = to_path(probe, "probe");
    auto p = run_released([&] { return pipeline::read_light_probe(path); });
    return std::make_shared<const render::LightProbe>(unwrap(std::move(p), path));
}

}  // namespace

void register_render(py::module_& m) {
    m.def(
        "render",
        [](const std::string& scene_name,
           const py::object& medium_obj,
           int spp,
           std::pair<int, int> size,
           const py::handle& probe,
           double probe_scale,
           std::optional<double> ior_arg,
           std::optional<std::string> phase,
           bool similarity,
           std::optional<double> glass_wall,
           std::optional<double> glass_base,
           std::optional<double> glass_ior,
           uint64_t seed,
           int64_t first_sample,
           int64_t max_depth,
           bool refractive_nee,
           bool single_wavelength,
           int threads,
           const py::handle& progress_obj,
           bool full_output) {
            const render::SceneKind kind = unwrap(render::parse_scene_kind(scene_name));
            render::RenderParams rp;
            rp.width = size.first;
            rp.height = size.second;
            rp.spp = spp;
            rp.first_sample = first_sample;
            rp.seed = seed;
            rp.threads = threads;
            rp.max_depth = max_depth;
            rp.refractive_nee = refractive_nee;
            rp.single_wavelength = single_wavelength;
            unwrap(rp.validate());

            float ior = 1.0f;
            std::shared_ptr<const render::Medium> medium;
            if (py::isinstance<py::str>(medium_obj)) {
                medium = named_medium(medium_obj.cast<std::string>(), phase.value_or("mie"), &ior);
            } else if (py::isinstance<py::dict>(medium_obj)) {
                if (phase) {
                    value_error(
                        "phase applies to a named medium only; a dict brings its own "
                        "phase function (Mie tables in 'phase', else HG with 'g')");
                }
                medium = medium_from_dict(py::reinterpret_borrow<py::dict>(medium_obj), &ior);
            } else {
                type_error(
                    "medium: expected \"milk\", \"water\", \"ice\" or a dict from "
                    "libhdr.media");
            }
            if (ior_arg) {
                ior = static_cast<float>(*ior_arg);
            }
            if (similarity) {
                medium = std::make_shared<const render::Medium>(medium->similarity());
            }
            // The glass wall (hdr-render --glass-wall): its values are checked by
            // Scene::validate.
            std::optional<render::GlassWall> wall;
            if (glass_wall) {
                wall = render::GlassWall{};
                wall->thickness = static_cast<float>(*glass_wall);
                wall->base = static_cast<float>(glass_base.value_or(wall->base));
                wall->ior = static_cast<float>(glass_ior.value_or(wall->ior));
            } else if (glass_base || glass_ior) {
                value_error("glass_base and glass_ior apply only with glass_wall");
            }
            std::shared_ptr<const render::LightProbe> env = make_probe(probe);
            render::Scene scene = render::make_builtin_scene(
                kind, medium, ior, env, static_cast<float>(rp.width) / rp.height, wall);
            scene.environment_scale = static_cast<float>(probe_scale);
            unwrap(scene.validate());

            std::atomic<bool> cancel{false};
            Progress progress(progress_obj, &cancel);
            auto result = run_cancellable(
                [&] { return render::render(scene, rp, progress.fn(), &cancel); }, &cancel);
            progress.rethrow();
            render::RenderResult r = unwrap(std::move(result));
            if (r.report.cancelled) {
                // Unreachable: only a signal or the callback cancels, and both raised above.
                throw std::runtime_error("render: cancelled");
            }
            py::dict rep;
            rep["paths"] = r.report.paths;
            rep["vertices"] = r.report.vertices;
            rep["mean_depth"] = r.report.mean_depth();
            rep["seconds"] = r.report.seconds;
            rep["threads"] = r.report.threads;
            rep["ior"] = ior;
            rep["metadata"] = metadata_to_dict(r.image.metadata());
            py::array image = image_to_array(std::move(r.image));
            if (full_output) {
                return py::object(py::make_tuple(image, rep));
            }
            return py::object(image);
        },
        py::kw_only(),
        py::arg("scene") = "milk-glass",
        py::arg("medium") = "milk",
        py::arg("spp") = 16,
        py::arg("size") = std::pair<int, int>{256, 256},
        py::arg("probe") = py::none(),
        py::arg("probe_scale") = 1.0,
        py::arg("ior") = py::none(),
        py::arg("phase") = py::none(),
        py::arg("similarity") = false,
        py::arg("glass_wall") = py::none(),
        py::arg("glass_base") = py::none(),
        py::arg("glass_ior") = py::none(),
        py::arg("seed") = 1,
        py::arg("first_sample") = 0,
        py::arg("max_depth") = 0,
        py::arg("refractive_nee") = true,
        py::arg("single_wavelength") = false,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        py::arg("full_output") = false,
        kRenderDoc);
}

}  // namespace hdr::python
