// SPDX-License-Identifier: MIT
// libhdr.recover_response / merge / merge_files / align (hdr/response, hdr/merge,
// hdr/pipeline/stack.h).

#include "hdr/io/exif.h"
#include "hdr/merge/align.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/stack.h"
#include "hdr/pipeline/stack.h"
#include "hdr/response/debevec.h"
#include "hdr/response/response_curve.h"
#include "hdr/response/weighting.h"

#include "common.h"

namespace hdr::python {
namespace {

const char* const kRecoverDoc =
    R"(recover_response(frames, exposures, *, lambda_=30.0, samples=1000, weighting="hat", loss="none", loss_scale=0.1, monotonic=True, max_iterations=50, sixteen_bit="binned", levels_16bit=1024, seed=1, threads=0, progress=None)
--

Recovers the camera response g(z) = ln f^-1(z) per channel from a registered bracket
(Debevec & Malik, SIGGRAPH 1997, eq. 3, solved with Ceres; hdr::response::
recover_response_debevec).

frames     list of uint8 (8-bit) or uint16 (16-bit) arrays, (H, W) or (H, W, 3), RGB order,
           all the same size. cv2.imread gives BGR: pass ``img[..., ::-1]``.
exposures  relative exposure values, one per frame (seconds, or t*ISO/N^2); only ratios count.
lambda_    smoothness weight (D&M eq. 3); samples: sample pixels; weighting: "hat",
           "triangle", "gaussian" or "uniform"; loss: robust loss "none", "huber" or "cauchy"
           with scale loss_scale (ln units); monotonic: g non-decreasing; max_iterations:
           the solver's trust-region iterations; sixteen_bit:
           "binned" (levels_16bit bins) or "linear" for 16-bit input; seed: sample selection.
threads    worker threads, 0 = all cores.
progress   optional callable(fraction), called from worker threads with the GIL held.

Returns ``curve``, a float64 array of shape (L, 3) (L = 256 for 8-bit, 65536 for 16-bit),
columns R, G, B, anchored at g(L/2) = 0 (OpenCV's CalibrateDebevec returns exp(g), BGR: compare
with ``numpy.exp(curve)[:, ::-1]``), and ``report``, a dict (converged, iterations, costs,
rms_residual per channel, samples_used, seconds, ...). Not converging is reported, not raised;
NotConvergedError means no usable curve. ValueError for bad frames or exposures (naming the
frame) or bad parameters. The GIL is released; Ctrl-C is raised when the solve returns.)";

const char* const kMergeDoc =
    R"(merge(frames, exposures, response=None, *, align=False, shifts=None, refine=None, weighting="hat", mean="arithmetic", weight_by_exposure=True, saturation_cutoff=0.94, confidence=False, lambda_=None, samples=None, threads=0, progress=None, full_output=False)
--

Merges a bracket into a radiance map (hdr::merge::merge_frames: optional alignment, response,
merge by Debevec & Malik eq. 6 with exposure-weighted frames).

frames     list of uint8/uint16 arrays (H, W) or (H, W, 3), RGB, same size (see
           recover_response); exposures: one relative exposure value per frame, any order.
response   None: recover it (Debevec & Malik, then the forward refinement unless
           refine=False; lambda_ and samples tune the recovery); "linear"; or a curve, the
           (L, 3) ln f^-1 array recover_response returns.
align      translate frames into register first (Ward 2003 median threshold bitmaps), or give
           ``shifts``, one (dx, dy) per frame.
weighting  w(z): "hat", "triangle", "gaussian", "uniform"; mean: "arithmetic" or "log"
           (OpenCV's MergeDebevec estimator, with weight_by_exposure=False).
saturation_cutoff  codes at or above this fraction of the top code get weight 0 (with
           weight_by_exposure, which weights frames by exposure time; Hasinoff et al. 2010).
confidence also return the per-pixel sum of weights.
threads    0 = all cores. progress: callable(fraction) over all stages.

Returns ``(radiance, confidence)``: float32 (H, W, C) arrays (confidence None unless asked).
With full_output=True, ``(radiance, confidence, info)`` where info holds "curve", "shifts" and
the reports ("calibration", "refinement", "alignment", "merge"). Options that do not apply to
the chosen response (refine or lambda_ with a given curve, shifts with align) raise ValueError.
The GIL is released; Ctrl-C is raised when the call returns.)";

const char* const kMergeFilesDoc =
    R"(merge_files(paths, exposures=None, response=None, *, align=False, refine=None, weighting="hat", mean="arithmetic", weight_by_exposure=True, saturation_cutoff=0.94, confidence=False, lambda_=None, samples=None, threads=0, progress=None, full_output=False)
--

``merge`` for a bracket on disk (hdr::pipeline::merge_stack; what the hdr-merge tool does):
reads the 8/16-bit JPEG/PNG/TIFF files ``paths``, takes the exposure values from ``exposures``
or, when None, from the files' EXIF (exposures_from_exif), and merges. ``response`` may also be
the path of a response CSV (hdr-merge --response-out). The other arguments (align, refine,
weighting, mean, weight_by_exposure, saturation_cutoff, confidence, lambda_, samples, threads,
progress, full_output) are merge's. Errors name the file; FileNotFoundError for a missing
frame.)";

const char* const kAlignDoc = R"(align(frames, exposures)
--

Integer translations that register ``frames`` (uint8/uint16 arrays, as for merge), taken with
relative exposure values ``exposures`` (only their order is used; Ward 2003 median threshold bitmaps with
hdr::merge::align_translation's guards for nearly black or white frames). ``shifts`` is a list of
(dx, dy), one per frame, for merge(shifts=...); ``report`` says per frame whether the shift was
measured ("trusted") or inherited.)";

py::dict selection_dict(const response::SampleSelectionReport& s) {
    py::dict d;
    d["candidates"] = s.candidates;
    d["rejected_gradient"] = s.rejected_gradient;
    d["rough_used"] = s.rough_used;
    d["reference_frame"] = s.reference_frame;
    return d;
}

py::dict response_report_dict(const response::ResponseReport& r) {
    py::dict d;
    d["converged"] = r.converged;
    d["iterations"] = r.iterations;
    d["initial_cost"] = r.initial_cost;
    d["final_cost"] = r.final_cost;
    d["message"] = r.message;
    d["samples_used"] = r.samples_used;
    d["equations"] = r.equations;
    d["levels_solved"] = r.levels_solved;
    d["rms_residual"] = py::make_tuple(r.rms_residual[0], r.rms_residual[1], r.rms_residual[2]);
    d["max_monotonic_violation"] = r.max_monotonic_violation;
    d["monotonic_rounds"] = r.monotonic_rounds;
    d["selection"] = selection_dict(r.selection);
    d["seconds"] = r.seconds;
    return d;
}

py::dict refine_report_dict(const merge::RefineReport& r) {
    py::dict d;
    d["iterations"] = r.iterations;
    d["rms_before"] = r.rms_before;
    d["rms_after"] = r.rms_after;
    d["observations"] = r.observations;
    d["pixel_step"] = r.pixel_step;
    d["seconds"] = r.seconds;
    return d;
}

py::list shifts_list(const std::vector<merge::Shift>& shifts) {
    py::list l;
    for (const merge::Shift& s : shifts) {
        l.append(py::make_tuple(s.dx, s.dy));
    }
    return l;
}

py::dict align_report_dict(const merge::AlignReport& r) {
    py::dict d;
    d["reference"] = r.reference;
    py::list frames;
    for (const merge::FrameAlignment& f : r.frames) {
        py::dict fd;
        fd["shift"] = py::make_tuple(f.shift.dx, f.shift.dy);
        fd["trusted"] = f.trusted;
        fd["aligned_to"] = f.aligned_to;
        fd["percentile"] = f.percentile;
        fd["bit_error"] = f.bit_error;
        fd["note"] = f.note;
        frames.append(fd);
    }
    d["frames"] = frames;
    return d;
}

py::dict merge_report_dict(const merge::MergeReport& r) {
    py::dict d;
    d["pixels"] = r.pixels;
    d["clipped_pixels"] = r.clipped_pixels;
    d["black_pixels"] = r.black_pixels;
    d["min_radiance"] = r.min_radiance;
    d["max_radiance"] = r.max_radiance;
    return d;
}

response::SixteenBitMode parse_sixteen_bit(const std::string& name) {
    if (name == "binned") {
        return response::SixteenBitMode::kBinned;
    }
    if (name == "linear") {
        return response::SixteenBitMode::kLinear;
    }
    value_error("sixteen_bit: unknown mode '" + name + "' (valid: binned, linear)");
}

/// The keyword arguments merge and merge_files share.
struct MergeArgs {
    py::object response = py::none();
    bool align = false;
    py::object shifts = py::none();
    std::optional<bool> refine;
    py::object weighting = py::str("hat");
    py::object mean = py::str("arithmetic");
    bool weight_by_exposure = true;
    double saturation_cutoff = 0.94;
    bool confidence = false;
    std::optional<double> lambda;
    std::optional<int> samples;
    int threads = 0;
};

/// StackMergeParams from the arguments; `csv` receives a response file path (merge_files
/// only, else nullptr: a str other than "linear" is an error).
merge::StackMergeParams stack_params(const MergeArgs& a, std::string* csv) {
    merge::StackMergeParams p;
    const response::Weighting w = parse_name(&response::parse_weighting, a.weighting, "weighting");
    p.merge.weighting = w;
    p.debevec.weighting = w;
    p.merge.mean = parse_name(&merge::parse_merge_mean, a.mean, "mean");
    p.merge.weight_by_exposure = a.weight_by_exposure;
    p.merge.saturation_cutoff = a.saturation_cutoff;
    p.merge.confidence = a.confidence;
    p.merge.threads = a.threads;
    p.debevec.threads = a.threads;
    p.align = a.align;

    if (a.response.is_none()) {
        p.response = merge::ResponseSource::kRecover;
        p.refine = a.refine.value_or(true);
        if (a.lambda) {
            p.debevec.lambda = *a.lambda;
        }
        if (a.samples) {
            p.debevec.samples.count = *a.samples;
        }
    } else {
        for (const auto& [given, name] : {std::pair{a.refine.has_value(), "refine"},
                                          std::pair{a.lambda.has_value(), "lambda_"},
                                          std::pair{a.samples.has_value(), "samples"}}) {
            if (given) {
                value_error(std::string(name) +
                            " applies only when the response is recovered (response=None)");
            }
        }
        if (py::isinstance<py::str>(a.response) || py::hasattr(a.response, "__fspath__")) {
            const std::string s = to_path(a.response, "response");
            if (s == "linear") {
                p.response = merge::ResponseSource::kLinear;
            } else if (csv != nullptr) {
                p.response = merge::ResponseSource::kGiven;
                *csv = s;
            } else {
                value_error("response: unknown name '" + s +
                            "' (valid: None, \"linear\", or an (L, 3) curve array)");
            }
        } else {
            p.response = merge::ResponseSource::kGiven;
            p.response_curve = curve_from_array(a.response);
        }
    }
    if (!a.shifts.is_none()) {
        if (a.align) {
            value_error("shifts and align=True exclude each other (align measures the shifts)");
        }
        if (py::isinstance<py::str>(a.shifts) || !py::isinstance<py::sequence>(a.shifts)) {
            type_error("shifts: expected a list of (dx, dy) pairs");
        }
        for (const py::handle s : py::reinterpret_borrow<py::sequence>(a.shifts)) {
            const auto pair = s.cast<std::pair<int, int>>();
            p.merge.shifts.push_back({pair.first, pair.second});
        }
    }
    unwrap(p.debevec.validate());
    unwrap(p.merge.validate());
    return p;
}

std::vector<std::pair<std::string, double>> stage_weights(const merge::StackMergeParams& p) {
    if (p.response != merge::ResponseSource::kRecover) {
        return {{"merging", 1.0}};
    }
    return {{"calibrating", 1.0}, {"refining", p.refine ? 1.0 : 0.0}, {"merging", 1.0}};
}

py::tuple merge_result(merge::StackMergeResult&& r, bool confidence, bool full_output) {
    py::dict info;
    if (full_output) {
        info["curve"] = curve_to_array(r.curve);
        info["shifts"] = r.alignment ? py::object(shifts_list([&] {
            std::vector<merge::Shift> s;
            for (const auto& f : r.alignment->frames) {
                s.push_back(f.shift);
            }
            return s;
        }()))
                                     : py::object(py::none());
        info["calibration"] =
            r.calibration ? py::object(response_report_dict(*r.calibration)) : py::none();
        info["refinement"] =
            r.refinement ? py::object(refine_report_dict(*r.refinement)) : py::none();
        info["alignment"] = r.alignment ? py::object(align_report_dict(*r.alignment)) : py::none();
        info["merge"] = merge_report_dict(r.merged.report);
    }
    py::object radiance = image_to_array(std::move(r.merged.radiance));
    py::object conf =
        confidence ? py::object(image_to_array(std::move(r.merged.confidence))) : py::none();
    if (full_output) {
        return py::make_tuple(radiance, conf, info);
    }
    return py::make_tuple(radiance, conf);
}

}  // namespace

py::array_t<double> curve_to_array(const response::ResponseCurve& curve) {
    py::array_t<double> a({static_cast<py::ssize_t>(curve.levels), py::ssize_t{3}});
    auto v = a.mutable_unchecked<2>();
    for (int z = 0; z < curve.levels; ++z) {
        for (int c = 0; c < 3; ++c) {
            v(z, c) = curve.g[static_cast<size_t>(c)][static_cast<size_t>(z)];
        }
    }
    return a;
}

response::ResponseCurve curve_from_array(const py::handle& obj) {
    const char* expected = "response: expected None, \"linear\" or an (L, 3) array of ln f^-1(z)";
    if (!py::isinstance<py::array>(obj) && !py::isinstance<py::list>(obj)) {
        type_error(std::string(expected) + ", got " +
                   py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>());
    }
    auto a = py::array_t<double, py::array::forcecast>::ensure(obj);
    if (!a) {
        PyErr_Clear();
        type_error(expected);
    }
    if (a.ndim() != 1 && !(a.ndim() == 2 && (a.shape(1) == 3 || a.shape(1) == 1))) {
        value_error(std::string(expected) + ", got an array of " + std::to_string(a.ndim()) +
                    " dimensions");
    }
    response::ResponseCurve curve;
    curve.levels = static_cast<int>(a.shape(0));
    for (py::ssize_t z = 0; z < a.shape(0); ++z) {
        for (int c = 0; c < 3; ++c) {
            const py::ssize_t col = a.ndim() == 1 || a.shape(1) == 1 ? 0 : c;
            const double v = a.ndim() == 1 ? a.at(z) : a.at(z, col);
            curve.g[static_cast<size_t>(c)].push_back(v);
        }
    }
    return curve;
}

void register_merge(py::module_& m) {
    m.def(
        "recover_response",
        [](const py::handle& frames_obj,
           const py::handle& exposures_obj,
           double lambda,
           int samples,
           const py::handle& weighting,
           const py::handle& loss,
           double loss_scale,
           bool monotonic,
           int max_iterations,
           const std::string& sixteen_bit,
           int levels_16bit,
           uint64_t seed,
           int threads,
           const py::handle& progress_obj) {
            FramesArg frames(frames_obj, "frames");
            const std::vector<double> exposures = to_doubles(exposures_obj, "exposures");
            response::DebevecParams p;
            p.lambda = lambda;
            p.samples.count = samples;
            p.samples.seed = seed;
            p.weighting = parse_name(&response::parse_weighting, weighting, "weighting");
            p.loss = parse_name(&response::parse_robust_loss, loss, "loss");
            p.loss_scale = loss_scale;
            p.monotonic = monotonic;
            p.max_iterations = max_iterations;
            p.sixteen_bit = parse_sixteen_bit(sixteen_bit);
            p.levels_16bit = levels_16bit;
            p.threads = threads;
            unwrap(p.validate());
            Progress progress(progress_obj);
            auto r = run_released([&] {
                return response::recover_response_debevec(
                    frames.get(), exposures, p, progress.fn());
            });
            progress.rethrow();
            response::DebevecResult d = unwrap(std::move(r));
            return py::make_tuple(curve_to_array(d.curve), response_report_dict(d.report));
        },
        py::arg("frames"),
        py::arg("exposures"),
        py::kw_only(),
        py::arg("lambda_") = 30.0,
        py::arg("samples") = 1000,
        py::arg("weighting") = "hat",
        py::arg("loss") = "none",
        py::arg("loss_scale") = 0.1,
        py::arg("monotonic") = true,
        py::arg("max_iterations") = 50,
        py::arg("sixteen_bit") = "binned",
        py::arg("levels_16bit") = 1024,
        py::arg("seed") = 1,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        kRecoverDoc);

    m.def(
        "merge",
        [](const py::handle& frames_obj,
           const py::handle& exposures_obj,
           const py::object& response,
           bool align,
           const py::object& shifts,
           std::optional<bool> refine,
           const py::object& weighting,
           const py::object& mean,
           bool weight_by_exposure,
           double saturation_cutoff,
           bool confidence,
           std::optional<double> lambda,
           std::optional<int> samples,
           int threads,
           const py::handle& progress_obj,
           bool full_output) {
            FramesArg frames(frames_obj, "frames");
            const std::vector<double> exposures = to_doubles(exposures_obj, "exposures");
            const merge::StackMergeParams p = stack_params(MergeArgs{response,
                                                                     align,
                                                                     shifts,
                                                                     refine,
                                                                     weighting,
                                                                     mean,
                                                                     weight_by_exposure,
                                                                     saturation_cutoff,
                                                                     confidence,
                                                                     lambda,
                                                                     samples,
                                                                     threads},
                                                           nullptr);
            Progress progress(progress_obj);
            const std::vector<CodeView> views = frames.views();  // in place when contiguous
            auto r = run_released([&] {
                return merge::merge_frames(std::span<const CodeView>(views),
                                           exposures,
                                           p,
                                           progress.stage_fn(stage_weights(p)));
            });
            progress.rethrow();
            return merge_result(unwrap(std::move(r)), confidence, full_output);
        },
        py::arg("frames"),
        py::arg("exposures"),
        py::arg("response") = py::none(),
        py::kw_only(),
        py::arg("align") = false,
        py::arg("shifts") = py::none(),
        py::arg("refine") = py::none(),
        py::arg("weighting") = "hat",
        py::arg("mean") = "arithmetic",
        py::arg("weight_by_exposure") = true,
        py::arg("saturation_cutoff") = 0.94,
        py::arg("confidence") = false,
        py::arg("lambda_") = py::none(),
        py::arg("samples") = py::none(),
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        py::arg("full_output") = false,
        kMergeDoc);

    m.def(
        "merge_files",
        [](const py::handle& paths_obj,
           const py::handle& exposures_obj,
           const py::object& response,
           bool align,
           std::optional<bool> refine,
           const py::object& weighting,
           const py::object& mean,
           bool weight_by_exposure,
           double saturation_cutoff,
           bool confidence,
           std::optional<double> lambda,
           std::optional<int> samples,
           int threads,
           const py::handle& progress_obj,
           bool full_output) {
            const std::vector<std::string> paths = to_paths(paths_obj, "paths");
            std::optional<std::vector<double>> exposures;
            if (!exposures_obj.is_none()) {
                exposures = to_doubles(exposures_obj, "exposures");
            }
            pipeline::StackParams p;
            static_cast<merge::StackMergeParams&>(p) = stack_params(MergeArgs{response,
                                                                              align,
                                                                              py::none(),
                                                                              refine,
                                                                              weighting,
                                                                              mean,
                                                                              weight_by_exposure,
                                                                              saturation_cutoff,
                                                                              confidence,
                                                                              lambda,
                                                                              samples,
                                                                              threads},
                                                                    &p.response_file);
            Progress progress(progress_obj);
            auto r = run_released([&]() -> Result<merge::StackMergeResult> {
                if (!exposures) {
                    HDR_ASSIGN_OR_RETURN(exposures, io::exposures_from_exif(paths));
                }
                return pipeline::merge_stack(
                    paths, *exposures, p, progress.stage_fn(stage_weights(p)));
            });
            progress.rethrow();
            if (!r.ok()) {
                std::vector<std::string> files = paths;
                if (!p.response_file.empty()) {
                    files.push_back(p.response_file);
                }
                throw_error(r.error(), files);
            }
            return merge_result(std::move(r).value(), confidence, full_output);
        },
        py::arg("paths"),
        py::arg("exposures") = py::none(),
        py::arg("response") = py::none(),
        py::kw_only(),
        py::arg("align") = false,
        py::arg("refine") = py::none(),
        py::arg("weighting") = "hat",
        py::arg("mean") = "arithmetic",
        py::arg("weight_by_exposure") = true,
        py::arg("saturation_cutoff") = 0.94,
        py::arg("confidence") = false,
        py::arg("lambda_") = py::none(),
        py::arg("samples") = py::none(),
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        py::arg("full_output") = false,
        kMergeFilesDoc);

    m.def(
        "align",
        [](const py::handle& frames_obj, const py::handle& exposures_obj) {
            FramesArg frames(frames_obj, "frames");
            const std::vector<double> exposures = to_doubles(exposures_obj, "exposures");
            merge::AlignResult r = unwrap(
                run_released([&] { return merge::align_translation(frames.get(), exposures); }));
            return py::make_tuple(shifts_list(r.shifts), align_report_dict(r.report));
        },
        py::arg("frames"),
        py::arg("exposures"),
        kAlignDoc);
}

}  // namespace hdr::python
