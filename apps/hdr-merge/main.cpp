// SPDX-License-Identifier: MIT
// hdr-merge: a bracketed exposure stack -> one radiance map (response recovered, loaded or
// linear; alignment by translation or ECC warps, detected by default; ghost-free merging), or a
// batch of stacks from a manifest; camera raw brackets merged linearly (raw.h).

#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <utility>

#include "hdr/io/image_io.h"
#include "hdr/io/stack_file.h"
#include "hdr/pipeline/raw_stack.h"
#include "hdr/pipeline/response_csv.h"
#include "hdr/pipeline/stack.h"
#include "hdr/plot/response_plot.h"

#include "capture.h"
#include "common/cli.h"
#include "common/options.h"
#include "common/outputs.h"
#include "common/resources.h"
#include "raw.h"

namespace {

using namespace hdr;
const char* const kTool = "hdr-merge";

const char* const kManifestHelp = R"(
Raw files (DNG, CR2/CR3, NEF, ARW, ... through LibRaw): exposure from their metadata, no
response (the data is linear), clipped samples get zero weight per channel, white balance
(--wb) and LibRaw's rgb_cam applied after the merge: linear Rec.709. See README "Raw files".
Stack files (--stack FILE): 'IMAGE SECONDS [F_NUMBER [ISO]]' lines (0.004 or 1/250; '#'
comments), or pfstools/hdrgen files ('IMAGE 1/SECONDS F_NUMBER ISO 0', e.g. from jpeg2hdrgen).
EXR output is half when every value fits half (|v| < 65520), else 32-bit float, and says so;
--half clamps to 65504 instead, --float always writes float. EXR is PIZ-compressed (lossless;
faster to write than ZIP here; hdr-convert --exr-compression recompresses).

Batch mode (--manifest FILE): one stack per line, 'OUTPUT INPUT...', '#' comments, paths
relative to FILE (double-quote paths with spaces). INPUT is one stack file (*.txt, *.stack,
*.hdrgen) or the images themselves (times from EXIF); output directories are created:
    out/0001.exr  stacks/0001.txt
    out/0002.exr  raw/0002_a.jpg raw/0002_b.jpg raw/0002_c.jpg
Outputs that already exist are skipped, so a rerun resumes. --shard I/N (0 <= I < N) takes
stacks I, I+N, I+2N, ... (counting from 0) for N machines or array tasks, e.g.
    sbatch --array=0-15 --wrap 'hdr-merge --manifest m.txt --shard $SLURM_ARRAY_TASK_ID/16'
    parallel -S host1,host2 --wd . hdr-merge --manifest m.txt --shard {}/8 ::: 0 1 2 3 4 5 6 7
(shared filesystem assumed). Batch mode takes no -o, IMAGEs, --stack, --times or side outputs.
Exposure values: t * ISO/ISO_0 * (N_0/N)^2 from EXIF or the stack file's columns (relative to
the first frame's ISO and f-number), or seconds from --times. Frames may share an exposure
value (they are averaged); only all-equal exposures are refused. Exit codes: 0 ok, 1 usage,
2 input/IO, 3 algorithm failure (batch: the first failure's code; other stacks still run);
interrupted by a signal: 128 + N (130 for Ctrl-C), no temporary file left.)";

using cli::Failure;
using cli::Outcome;

Failure usage(Error e) {
    return {cli::kExitUsage, std::move(e)};
}

/// A library error, with the exit code its ErrorCode maps to (bad data and I/O: 2).
Failure failure(Error e) {
    const int code = cli::exit_code_for(e);
    return {code, std::move(e)};
}

struct Options {
    std::string output, stack, times, response_out, response_in, plot, weights_out, manifest;
    std::string shard, weight = "hat", mean = "arithmetic";
    std::vector<std::string> images;
    bool linear = false, quiet = false, equal_frame_weights = false;
    bool no_refine = false, verbose = false, half = false, full_float = false;
    int threads = 0;
    response::DebevecParams debevec;
    hdr_merge::CaptureOptions capture;
    hdr_merge::RawOptions raw;
    const CLI::App* app = nullptr;  ///< for the flags a raw stack refuses
};

void note(const Options& o, const std::string& msg) {
    if (!o.quiet) {
        std::cerr << kTool << ": " << msg << "\n";
    }
}

Result<std::vector<double>> parse_times(const std::string& list) {
    std::vector<double> t;
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) {
        Result<double> v = io::parse_seconds(item);
        if (!v.ok()) {
            return v.error().with_context("--times");
        }
        t.push_back(*v);
    }
    return t;
}

/// Writes one radiance-like image and passes on what the writer did at its format's limits.
Result<void> write_hdr(const Options& o, const std::string& path, const Image& image) {
    io::WriteOptions w;
    // PIZ: lossless like the library's ZIP default, faster to write and smaller on real
    // merges (measured in docs/measurements.md, "#17 whole merge").
    w.exr_compression = io::ExrCompression::kPiz;
    if (o.half || o.full_float) {
        w.half = o.half;
    }
    io::WriteReport report;
    HDR_RETURN_IF_ERROR(io::write_image(path, image, w, &report));
    for (const std::string& n : report.notes) {
        note(o, path + ": " + n);
    }
    return {};
}

/// One stack: its frames and their exposure values -> o.output (+ optional side outputs). The
/// outputs' names and formats were checked by run_single.
Result<void> merge_stack(const Options& o, const pipeline::StackFrames& frames) {
    pipeline::StackParams sp;
    sp.response = o.linear                 ? merge::ResponseSource::kLinear
                  : !o.response_in.empty() ? merge::ResponseSource::kGiven
                                           : merge::ResponseSource::kRecover;
    sp.response_file = o.response_in;
    hdr_merge::apply_capture(o.capture, &sp);
    sp.debevec = o.debevec;
    sp.debevec.threads = o.threads;
    sp.merge.weighting = o.debevec.weighting;
    sp.merge.mean = *merge::parse_merge_mean(o.mean);
    sp.merge.weight_by_exposure = !o.equal_frame_weights;
    sp.refine = !o.no_refine;
    sp.merge.threads = o.threads;
    sp.merge.confidence = !o.weights_out.empty();
    cli::StageProgress progress(kTool, o.quiet);
    Result<merge::StackMergeResult> r =
        pipeline::merge_stack(frames.images, frames.exposures, sp, progress.callback());
    progress.finish();
    if (!r.ok()) {
        return r.error();
    }
    for (const std::string& line : hdr_merge::capture_notes(*r, frames.images)) {
        note(o, line);
    }
    if (r->calibration && o.verbose) {
        note(o, "response: " + r->calibration->to_string());
    }
    if (r->refinement) {
        note(o, "response " + r->refinement->to_string());
    }
    const size_t dropped = frames.images.size() - r->kept.size();
    note(o,
         "merged " + std::to_string(r->kept.size()) + " frames" +
             (dropped ? " (" + std::to_string(dropped) + " dropped by the alignment)" : "") + ": " +
             r->merged.report.to_string());
    if (!o.response_out.empty()) {
        HDR_RETURN_IF_ERROR(pipeline::write_response_csv(o.response_out, r->curve));
    }
    if (!o.plot.empty()) {
        Result<Image> picture = plot::draw_response_plot(r->curve);
        if (!picture.ok()) {
            return picture.error().with_context(o.plot);
        }
        HDR_RETURN_IF_ERROR(io::write_image(o.plot, *picture));  // format by extension
    }
    if (sp.merge.confidence) {
        HDR_RETURN_IF_ERROR(write_hdr(o, o.weights_out, r->merged.confidence));
    }
    if (!o.capture.ghost_mask.empty()) {
        HDR_RETURN_IF_ERROR(write_hdr(o, o.capture.ghost_mask, merge::ghost_mask(*r->deghost)));
    }
    // Last, so that the output's existence means the stack is done (batch mode relies on it).
    return write_hdr(o, o.output, r->merged.radiance);
}

/// A raw stack: read with LibRaw and merged linearly (pipeline::merge_raw_stack) -> o.output.
Result<void> merge_raw(const Options& o, const pipeline::StackFrames& frames) {
    cli::StageProgress progress(kTool, o.quiet);
    Result<pipeline::RawStackResult> r =
        pipeline::merge_raw_stack(frames.images,
                                  frames.exposures,
                                  hdr_merge::raw_params(o.raw, o.threads),
                                  progress.callback());
    progress.finish();
    if (!r.ok()) {
        return r.error();
    }
    for (const std::string& line : hdr_merge::raw_notes(*r, frames.images)) {
        note(o, line);
    }
    note(
        o,
        "merged " + std::to_string(frames.images.size()) + " raw frames: " + r->report.to_string());
    return write_hdr(o, o.output, r->radiance);
}

bool is_hdr_format(io::FileFormat f) {
    return f == io::FileFormat::kRgbe || f == io::FileFormat::kExr || f == io::FileFormat::kPfm;
}

/// The names and formats of the outputs, all before any work: distinct, not inputs, in
/// writable directories (cli::check_outputs), and each in a format it can be written in.
Outcome check_output_names(const Options& o, const std::vector<std::string>& images) {
    if (Result<void> r = cli::check_outputs({{"-o", o.output},
                                             {"--response-out", o.response_out},
                                             {"--plot", o.plot},
                                             {"--weights-out", o.weights_out},
                                             {"--ghost-mask", o.capture.ghost_mask}},
                                            images);
        !r.ok()) {
        return failure(r.error());
    }
    // The same frame twice (with two exposure times) is not two measurements.
    if (Result<void> r = cli::check_distinct_files(images, "the stack's frames"); !r.ok()) {
        return usage(r.error());
    }
    bool any_exr = false;
    for (const auto& [flag, out] :
         {std::pair{"-o", o.output}, std::pair{"--weights-out", o.weights_out}}) {
        if (out.empty()) {
            continue;
        }
        Result<io::FileFormat> f = io::format_from_extension(out);
        if (!f.ok()) {
            return usage(f.error());
        }
        if (!is_hdr_format(*f)) {
            return usage(
                make_error(ErrorCode::kInvalidArgument,
                           out,
                           std::string(flag) + ": not an HDR format (use .hdr, .exr or .pfm)"));
        }
        any_exr = any_exr || *f == io::FileFormat::kExr;
    }
    if ((o.half || o.full_float) && !any_exr) {
        return usage(make_error(ErrorCode::kInvalidArgument,
                                "",
                                std::string(o.half ? "--half" : "--float") +
                                    " applies to .exr outputs only (-o " + o.output + ")"));
    }
    for (const auto& [flag, out] :
         {std::pair{"--plot", o.plot}, std::pair{"--ghost-mask", o.capture.ghost_mask}}) {
        if (out.empty()) {
            continue;
        }
        if (Result<io::FileFormat> f = io::format_from_extension(out); !f.ok()) {
            return usage(f.error().with_context(flag));
        }
    }
    if (!o.response_out.empty()) {
        const std::string ext = std::filesystem::path(o.response_out).extension().string();
        if (ext != ".csv" && ext != ".CSV") {
            return usage(make_error(ErrorCode::kInvalidArgument,
                                    o.response_out,
                                    "--response-out writes CSV text: name it .csv"));
        }
    }
    return std::nullopt;
}

Outcome run_single(const Options& o) {
    if (!o.stack.empty() && (!o.images.empty() || !o.times.empty())) {
        return usage(make_error(ErrorCode::kInvalidArgument,
                                "",
                                "--stack lists the images and times: give no IMAGEs or --times"));
    }
    if (o.stack.empty() && o.images.empty()) {
        return usage(
            make_error(ErrorCode::kInvalidArgument, "", "no images (give IMAGEs or --stack)"));
    }
    // The frames' names come first (a stack file is read for them), then every output is
    // checked, then the exposures are read.
    Result<pipeline::StackFrames> frames =
        o.stack.empty() ? Result<pipeline::StackFrames>(pipeline::StackFrames{})
                        : pipeline::frames_from_stack_file(o.stack);
    if (!frames.ok()) {
        return failure(frames.error());
    }
    const std::vector<std::string> images = o.stack.empty() ? o.images : frames->images;
    Result<bool> raw = pipeline::is_raw_stack(images);
    if (!raw.ok()) {
        return usage(raw.error());
    }
    if (Result<void> r = hdr_merge::check_raw_flags(*o.app, o.raw, *raw); !r.ok()) {
        return usage(r.error());
    }
    if (*raw && !o.stack.empty()) {
        return usage(make_error(ErrorCode::kInvalidArgument,
                                o.stack,
                                "lists raw files: give them as IMAGEs (their exposure comes "
                                "from their metadata)"));
    }
    if (Outcome bad = check_output_names(o, images)) {
        return bad;
    }
    if (*raw) {
        frames = pipeline::frames_from_raw(images);
        if (!frames.ok()) {
            return failure(frames.error());
        }
    } else if (!o.times.empty()) {
        Result<std::vector<double>> t = parse_times(o.times);
        if (!t.ok()) {
            return usage(t.error());
        }
        frames = pipeline::frames_from_times(images, *t);
        if (!frames.ok()) {
            // A count that does not match is the command line's fault (exit 1); equal or bad
            // values are the data's (exit 2).
            const Error& e = frames.error();
            return failure(e.code == ErrorCode::kInvalidArgument ? e.with_context("--times") : e);
        }
    } else if (o.stack.empty()) {
        frames = pipeline::frames_from_exif(images);
        if (!frames.ok()) {
            return failure(frames.error());
        }
    }
    if (Result<void> r = hdr_merge::check_reference(o.capture, frames->images.size()); !r.ok()) {
        return usage(r.error());
    }
    for (const std::string& n : frames->notes) {
        note(o, n);
    }
    if (!o.quiet) {
        std::cerr << frames->table();
    }
    if (Result<void> r = *raw ? merge_raw(o, *frames) : merge_stack(o, *frames); !r.ok()) {
        return failure(r.error());
    }
    return std::nullopt;
}

int run_batch(const Options& o) {
    return cli::run_manifest(kTool, o.manifest, o.shard, o.quiet, [&](const io::ManifestEntry& e) {
        Options job = o;
        job.images = e.images;
        job.stack = e.stack;
        job.output = e.output;
        return run_single(job);
    });
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Merge a bracketed exposure stack into an HDR radiance map (.hdr, .exr, .pfm)."};
    cli::init_app(app, kTool);
    Options o;
    o.app = &app;
    app.add_option("IMAGE",
                   o.images,
                   "frames of one stack: 8/16-bit JPEG, PNG, TIFF, or camera raw files (DNG, "
                   "CR2, CR3, NEF, ARW, ...)");
    app.add_option("-o,--output", o.output, "output radiance map: OUT.hdr, OUT.exr or OUT.pfm");
    app.add_option("--stack",
                   o.stack,
                   "stack file: 'IMAGE SECONDS [F_NUMBER [ISO]]' lines, or a pfstools .hdrgen");
    app.add_option("--times", o.times, "exposure seconds for the IMAGEs, in order: T1,T2,...");
    app.add_option("--response-out", o.response_out, "write the response CSV (z,r,g,b of ln f^-1)");
    auto* rin = app.add_option("--response-in", o.response_in, "use a saved response CSV");
    auto* lin = app.add_flag("--linear", o.linear, "assume a linear response");
    rin->excludes(lin);
    app.add_option("--weight", o.weight, "weighting w(z): hat, triangle, gaussian, uniform");
    app.add_option("--mean", o.mean, "average of estimates: arithmetic or log (OpenCV style)");
    app.add_flag("--equal-frame-weights",
                 o.equal_frame_weights,
                 "weight frames by w(z) only (D&M eq. 6), not also by exposure (photon noise)");
    app.add_flag("--no-refine",
                 o.no_refine,
                 "keep the Debevec-Malik curve as solved (no forward refit against the frames)");
    app.add_option("--samples", o.debevec.samples.count, "sample pixels for calibration")
        ->check(cli::greater_than(0));
    app.add_option("--lambda", o.debevec.lambda, "smoothness of the recovered response")
        ->check(cli::at_least(0));
    // The value μ = 30 was chosen on the tuning scenes; what it does on held-out ones is in
    // docs/measurements.md "#17 response at 3 stops".
    app.add_flag("--cross-channel{30}",
                 o.debevec.cross_channel,
                 "recover R, G, B jointly with a shared-shape prior of weight MU "
                 "(--cross-channel=MU; 30 if none given; off by default): on held-out 3-stop "
                 "brackets 3-27 % lower response error, docs/measurements.md #17 \"response "
                 "at 3 stops\"")
        ->check(cli::at_least(0));
    hdr_merge::add_capture_options(app, &o.capture);
    hdr_merge::add_raw_options(app, &o.raw);
    app.add_option("--plot", o.plot, "write a plot of the response (format by extension)");
    app.add_option("--weights-out", o.weights_out, "write the per-pixel weight sum (confidence)");
    cli::add_threads_option(app, &o.threads);
    auto* half = app.add_flag(
        "--half", o.half, "EXR: 16-bit half even past 65504 (clamped; default: half if it fits)");
    app.add_flag("--float", o.full_float, "EXR: 32-bit float (default: half if every value fits)")
        ->excludes(half);
    cli::add_quiet_flag(app, &o.quiet);
    app.add_flag("-v,--verbose", o.verbose, "also the response solver's report");
    auto* man = app.add_option("--manifest", o.manifest, "batch mode: a list of stacks (below)");
    app.add_option("--shard", o.shard, "batch mode: take every N-th stack, starting at I (I/N)")
        ->needs(man);
    app.footer(kManifestHelp);
    int rc = 0;
    if (!cli::parse(app, argc, argv, &rc)) {
        return rc;
    }
    // Flags of response recovery act only when the response is recovered.
    if (o.linear || !o.response_in.empty()) {
        if (Result<void> r = cli::refuse_given(
                app,
                {"--samples", "--lambda", "--cross-channel", "--no-refine"},
                o.linear ? "with --linear (no response is recovered)"
                         : "with --response-in (the response is given, not recovered)");
            !r.ok()) {
            return cli::report_error(kTool, r.error());
        }
    }
    if (Result<void> r = hdr_merge::check_capture_flags(app, o.capture); !r.ok()) {
        return cli::report_error(kTool, r.error());
    }
    // --threads caps every parallel stage (reading, alignment, merging); Ceres gets it too.
    const cli::ThreadLimit thread_limit(kTool, o.threads, o.quiet);
    o.threads = thread_limit.threads();
    static const cli::EnumTable<response::Weighting> kWeights(
        "weighting",
        {{"hat", response::Weighting::kHat},
         {"triangle", response::Weighting::kTriangle},
         {"gaussian", response::Weighting::kGaussian},
         {"uniform", response::Weighting::kUniform}});
    Result<response::Weighting> w = kWeights.lookup(o.weight);
    if (!w.ok()) {
        return cli::report_error(kTool, w.error());
    }
    o.debevec.weighting = *w;
    if (Result<merge::MergeMean> m = merge::parse_merge_mean(o.mean); !m.ok()) {
        return cli::report_error(kTool, m.error());
    }
    if (!o.manifest.empty()) {
        if (!o.output.empty() || !o.images.empty() || !o.stack.empty() || !o.times.empty() ||
            !o.response_out.empty() || !o.plot.empty() || !o.weights_out.empty() ||
            !o.capture.ghost_mask.empty()) {
            return cli::report_error(kTool,
                                     make_error(ErrorCode::kInvalidArgument,
                                                "",
                                                "--manifest takes no -o, IMAGEs, --stack, --times, "
                                                "--response-out, --plot, --weights-out or "
                                                "--ghost-mask"));
        }
        return run_batch(o);
    }
    if (o.output.empty()) {
        return cli::report_error(
            kTool,
            make_error(ErrorCode::kInvalidArgument, "", "-o/--output is required (see --help)"));
    }
    if (Outcome f = run_single(o)) {
        cli::report_error(kTool, f->error);
        return f->exit_code;
    }
    return cli::kExitOk;
}
