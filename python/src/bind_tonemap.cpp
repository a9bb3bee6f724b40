// SPDX-License-Identifier: MIT
// libhdr.tonemap_linear / tonemap_ward (hdr/tonemap).

#include "hdr/tonemap/display.h"
#include "hdr/tonemap/linear.h"
#include "hdr/tonemap/ward_histogram.h"

#include "common.h"

namespace hdr::python {
namespace {

const char* const kLinearDoc =
    R"(tonemap_linear(image, *, mode="whole", range_fraction=None, percentile=None, exposure=0.0, transfer="srgb", gamma=None, threads=0)
--

Linear tone reproduction: one scale for the whole image, then clipping with hue kept
(hdr::tonemap::tonemap_linear). ``image`` is float32 (H, W) or (H, W, C), C = 1, 3 or 4
(alpha is dropped), radiance in any unit.

mode            "whole": the largest value is white; "lower": the lower ``range_fraction`` of
                [0, max] maps linearly (the rest clips); "percentile": the ``percentile``-th
                luminance percentile is white; "exposure": value 1 is white.
exposure        extra exposure in stops (any mode).
transfer        display encoding: "srgb", "gamma" (with ``gamma``, e.g. 2.2) or "linear".
threads         worker threads, 0 = all cores.

Returns ``(display, report)``: encoded display values in [0, 1], float32 (H, W, 3) (1 channel
for grey input), and a dict (white, scale, max_value, clipped_pixels, faults, histogram, curve).
Options of another mode raise ValueError.)";

const char* const kWardDoc =
    R"(tonemap_ward(image, *, human=False, contrast=None, glare=None, color_loss=None, acuity=None, ld_min=1.0, ld_max=100.0, fov=None, scale=None, view=None, transfer="srgb", gamma=None, seed=1, threads=0, progress=None)
--

Ward Larson, Rushmeier & Piatko's histogram adjustment (IEEE TVCG 1997), optionally with its
human visibility model (hdr::tonemap::tonemap_ward; pcond in Radiance).

image       float32 (H, W) or (H, W, C) radiance, C = 1, 3 or 4; with the default scale 179
            lm/W, pixels are W/sr/m^2 (Radiance's convention).
human       the whole visibility model (pcond -h); contrast, glare, color_loss, acuity set or
            clear its parts one by one (each overrides ``human``).
ld_min, ld_max  display luminance range, cd/m^2.
fov         horizontal field of view in degrees; default from ``view`` (a Radiance VIEW string,
            e.g. metadata["view"] of ``read``), else 40 degrees across the longer side.
scale       cd/m^2 per unit of pixel luminance (default 179).
transfer    "srgb", "gamma" (with ``gamma``) or "linear". seed: the histogram's stratified
            samples (deterministic). threads: 0 = all cores. progress: callable(fraction).

Returns ``(display, report)``: encoded display values in [0, 1], float32 (H, W, 3) (1 channel
for grey input), and a dict (the curve, histogram, foveal size, fallbacks, applied human parts,
notes on skipped ones, ...). The GIL is released; Ctrl-C is raised when the call returns.)";

py::dict faults_dict(const tonemap::InputFaults& f) {
    py::dict d;
    d["negative_pixels"] = f.negative_pixels;
    d["nonfinite_pixels"] = f.nonfinite_pixels;
    return d;
}

py::dict histogram_dict(const tonemap::LogHistogram& h) {
    py::dict d;
    d["log_min"] = h.log_min;
    d["log_max"] = h.log_max;
    d["counts"] = to_array(h.counts);
    return d;
}

py::dict curve_points_dict(const std::vector<tonemap::CurvePoint>& points) {
    std::vector<double> world, value, lum;
    for (const auto& p : points) {
        world.push_back(p.world);
        value.push_back(p.display_value);
        lum.push_back(p.display_luminance);
    }
    py::dict d;
    d["world"] = to_array(world);
    d["display_value"] = to_array(value);
    d["display_luminance"] = to_array(lum);
    return d;
}

py::dict human_dict(const tonemap::HumanVisibility& h) {
    py::dict d;
    d["contrast"] = h.contrast;
    d["glare"] = h.glare;
    d["color_loss"] = h.color_loss;
    d["acuity"] = h.acuity;
    return d;
}

tonemap::DisplayParams display_params(const std::string& transfer, std::optional<double> gamma) {
    tonemap::DisplayParams d;
    if (transfer == "srgb") {
        d.transfer = tonemap::TransferFunction::kSrgb;
    } else if (transfer == "gamma") {
        d.transfer = tonemap::TransferFunction::kGamma;
    } else if (transfer == "linear") {
        d.transfer = tonemap::TransferFunction::kLinear;
    } else {
        value_error("transfer: unknown name '" + transfer + "' (valid: srgb, gamma, linear)");
    }
    if (gamma) {
        if (d.transfer != tonemap::TransferFunction::kGamma) {
            value_error("gamma applies only with transfer=\"gamma\"");
        }
        d.gamma = *gamma;
    }
    return d;
}

}  // namespace

void register_tonemap(py::module_& m) {
    m.def(
        "tonemap_linear",
        [](const py::handle& image,
           const std::string& mode,
           std::optional<double> range_fraction,
           std::optional<double> percentile,
           double exposure,
           const std::string& transfer,
           std::optional<double> gamma,
           int threads) {
            tonemap::LinearParams p;
            if (mode == "whole") {
                p.mode = tonemap::LinearMode::kWholeRange;
            } else if (mode == "lower") {
                p.mode = tonemap::LinearMode::kLowerRange;
            } else if (mode == "percentile") {
                p.mode = tonemap::LinearMode::kPercentile;
            } else if (mode == "exposure") {
                p.mode = tonemap::LinearMode::kExposure;
            } else {
                value_error("mode: unknown name '" + mode +
                            "' (valid: whole, lower, percentile, exposure)");
            }
            if (range_fraction) {
                if (p.mode != tonemap::LinearMode::kLowerRange) {
                    value_error("range_fraction applies only with mode=\"lower\"");
                }
                p.range_fraction = *range_fraction;
            } else if (p.mode == tonemap::LinearMode::kLowerRange) {
                value_error("mode=\"lower\" needs range_fraction (the fraction of [0, max])");
            }
            if (percentile) {
                if (p.mode != tonemap::LinearMode::kPercentile) {
                    value_error("percentile applies only with mode=\"percentile\"");
                }
                p.percentile = *percentile;
            }
            p.exposure_stops = exposure;
            p.display = display_params(transfer, gamma);
            p.threads = threads;
            unwrap(p.validate());
            ImageArg in(image, "image");
            tonemap::LinearResult r = unwrap(run_released([&] {
                return in.copies() ? tonemap::tonemap_linear(in.take(), p)
                                   : tonemap::tonemap_linear(in.get(), p);
            }));
            py::dict rep;
            rep["faults"] = faults_dict(r.report.faults);
            rep["max_value"] = r.report.max_value;
            rep["white"] = r.report.white;
            rep["scale"] = r.report.scale;
            rep["clipped_pixels"] = r.report.clipped_pixels;
            rep["histogram"] = histogram_dict(r.report.histogram);
            rep["curve"] = curve_points_dict(r.report.curve);
            return py::make_tuple(image_to_array(std::move(r.image)), rep);
        },
        py::arg("image"),
        py::kw_only(),
        py::arg("mode") = "whole",
        py::arg("range_fraction") = py::none(),
        py::arg("percentile") = py::none(),
        py::arg("exposure") = 0.0,
        py::arg("transfer") = "srgb",
        py::arg("gamma") = py::none(),
        py::arg("threads") = 0,
        kLinearDoc);

    m.def(
        "tonemap_ward",
        [](const py::handle& image,
           bool human,
           std::optional<bool> contrast,
           std::optional<bool> glare,
           std::optional<bool> color_loss,
           std::optional<bool> acuity,
           double ld_min,
           double ld_max,
           std::optional<double> fov,
           std::optional<double> scale,
           std::optional<std::string> view,
           const std::string& transfer,
           std::optional<double> gamma,
           uint64_t seed,
           int threads,
           const py::handle& progress_obj) {
            tonemap::WardParams p;
            p.ld_min = ld_min;
            p.ld_max = ld_max;
            p.fov_degrees = fov;
            p.scale = scale;
            if (human) {
                p.human = tonemap::HumanVisibility::all();
            }
            p.human.contrast = contrast.value_or(p.human.contrast);
            p.human.glare = glare.value_or(p.human.glare);
            p.human.color_loss = color_loss.value_or(p.human.color_loss);
            p.human.acuity = acuity.value_or(p.human.acuity);
            p.display = display_params(transfer, gamma);
            p.seed = seed;
            p.threads = threads;
            unwrap(p.validate());
            ImageArg in(image, "image");
            if (view) {
                Metadata md;
                md.set(kMetaView, *view);
                in.set_metadata(std::move(md));
            }
            Progress progress(progress_obj);
            auto result = run_released([&] {
                return in.copies() ? tonemap::tonemap_ward(in.take(), p, progress.fn())
                                   : tonemap::tonemap_ward(in.get(), p, progress.fn());
            });
            progress.rethrow();
            tonemap::WardResult r = unwrap(std::move(result));
            const tonemap::WardReport& w = r.report;
            py::dict rep;
            rep["faults"] = faults_dict(w.faults);
            rep["scale"] = w.scale;
            rep["fov"] = py::make_tuple(w.fov_h, w.fov_v);
            rep["fov_source"] = w.fov_source;
            rep["foveal_size"] = py::make_tuple(w.foveal_width, w.foveal_height);
            rep["point_samples"] = w.point_samples;
            rep["histogram"] = histogram_dict(w.histogram);
            rep["adjusted"] = to_array(w.adjusted);
            rep["ceiling_iterations"] = w.ceiling_iterations;
            rep["log_average"] = w.log_average;
            rep["world_min"] = w.world_min;
            rep["world_max"] = w.world_max;
            rep["linear_fallback"] = w.linear_fallback;
            rep["fallback_reason"] = w.fallback_reason;
            rep["applied"] = human_dict(w.applied);
            rep["notes"] = w.notes;
            py::dict curve;
            curve["ld_min"] = w.curve.ld_min;
            curve["ld_max"] = w.curve.ld_max;
            curve["linear"] = w.curve.linear;
            curve["linear_scale"] = w.curve.linear_scale;
            curve["bw_min"] = w.curve.bw_min;
            curve["bw_max"] = w.curve.bw_max;
            curve["cdf"] = to_array(w.curve.cdf);
            curve["black"] = w.curve.black;
            rep["curve"] = curve;
            rep["curve_points"] = curve_points_dict(w.curve_points);
            rep["clipped_pixels"] = w.clipped_pixels;
            return py::make_tuple(image_to_array(std::move(r.image)), rep);
        },
        py::arg("image"),
        py::kw_only(),
        py::arg("human") = false,
        py::arg("contrast") = py::none(),
        py::arg("glare") = py::none(),
        py::arg("color_loss") = py::none(),
        py::arg("acuity") = py::none(),
        py::arg("ld_min") = 1.0,
        py::arg("ld_max") = 100.0,
        py::arg("fov") = py::none(),
        py::arg("scale") = py::none(),
        py::arg("view") = py::none(),
        py::arg("transfer") = "srgb",
        py::arg("gamma") = py::none(),
        py::arg("seed") = 1,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        kWardDoc);
}

}  // namespace hdr::python
