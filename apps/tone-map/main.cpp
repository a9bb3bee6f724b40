// SPDX-License-Identifier: MIT
// tone-map: map a radiance map (.hdr, .exr, .pfm) to an 8/16-bit display image.
//
//   tone-map [options] IN.{hdr,exr,pfm} -o OUT.{png,jpg,tif}
//
// Thin wrapper: parses flags into hdr::tonemap params, calls the library, writes with io.

#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hdr/io/image_io.h"
#include "hdr/plot/histogram_plot.h"
#include "hdr/tonemap/linear.h"
#include "hdr/tonemap/ward_histogram.h"

#include "common/cli.h"
#include "common/options.h"
#include "common/outputs.h"
#include "common/resources.h"

namespace {

using namespace hdr;

constexpr const char* kTool = "tone-map";

enum class Op { kLinear, kWard };

// The command line as given.
struct Options {
    std::string input;
    std::string output;
    std::string op_name = "ward";
    std::optional<double> range;
    std::optional<double> percentile;
    std::optional<double> exposure;
    bool human = false;
    tonemap::HumanVisibility parts;
    tonemap::WardParams ward;  // --ld-max, --ld-min
    std::optional<double> fov;
    std::optional<double> scale;
    std::optional<double> gamma;
    int bits = 8;
    std::string histogram_out;
    int threads = 0;
    bool quiet = false;
};

// What an operator produced: the display image, the input's faults, the histogram plot's data.
struct Mapped {
    Image image;
    tonemap::InputFaults faults;
    plot::HistogramPlotData plot;
};

int usage_error(const std::string& msg) {
    std::cerr << kTool << ": error: " << msg << "\n";
    return cli::kExitUsage;
}

// Declares the flags, bound to `o`.
void add_options(CLI::App& app, Options* o) {
    app.add_option("input", o->input, "input radiance map (.hdr, .exr, .pfm)")->required();
    app.add_option("-o,--output", o->output, "output display image (.png, .jpg, .tif)")->required();
    app.add_option("--op", o->op_name, "operator: linear or ward");
    auto* range_opt = app.add_option(
        "--range",
        o->range,
        "linear: map the lower fraction F of [0, max luminance] linearly, clip the rest");
    auto* pct_opt = app.add_option(
        "--percentile", o->percentile, "linear: map the P-th luminance percentile to white");
    app.add_option("--exposure",
                   o->exposure,
                   "linear: exposure adjustment in stops, applied after the white point "
                   "(--range, --percentile, else the image maximum); 0 changes nothing");
    app.add_flag("--human", o->human, "ward: the whole human visibility model (all four below)");
    app.add_flag("--contrast", o->parts.contrast, "ward: human contrast sensitivity (tvi ceiling)");
    app.add_flag("--glare", o->parts.glare, "ward: veiling glare from bright sources");
    app.add_flag("--color-loss", o->parts.color_loss, "ward: scotopic loss of colour in the dark");
    app.add_flag("--acuity", o->parts.acuity, "ward: loss of visual acuity in the dark");
    app.add_option("--ld-max", o->ward.ld_max, "ward: display white luminance, cd/m2");
    app.add_option("--ld-min", o->ward.ld_min, "ward: darkest usable display luminance, cd/m2");
    app.add_option(
        "--fov", o->fov, "ward: horizontal field of view, degrees (default: VIEW, else 40)");
    app.add_option("--scale", o->scale, "ward: cd/m2 per unit pixel luminance (default 179)");
    app.add_option("--gamma", o->gamma, "encode with a pure power 1/G instead of sRGB");
    app.add_option("--bits", o->bits, "bits per channel of the output: 8 or 16");
    app.add_option("--histogram-out",
                   o->histogram_out,
                   "also write a PNG of the luminance histogram and the mapping curve");
    cli::add_threads_option(app, &o->threads);
    cli::add_quiet_flag(app, &o->quiet);
    range_opt->excludes(pct_opt);
}

// The operator named by --op (ward unless given); a usage error naming each flag of the other
// operator. A linear flag never switches the operator by itself: the choice is made by --op
// only, so that a command line means one thing (issue #20). Returns kExitOk or the exit code.
int choose_operator(const CLI::App& app, const Options& o, Op* op) {
    const cli::EnumTable<Op> ops("operator", {{"linear", Op::kLinear}, {"ward", Op::kWard}});
    auto op_lookup = ops.lookup(o.op_name);
    if (!op_lookup.ok()) {
        return usage_error(op_lookup.error().message);
    }
    *op = *op_lookup;
    Result<void> r = *op == Op::kWard
                         ? cli::refuse_given(app,
                                             {"--range", "--percentile", "--exposure"},
                                             "to the ward operator (the default): add --op linear")
                         : cli::refuse_given(app,
                                             {"--human",
                                              "--contrast",
                                              "--glare",
                                              "--color-loss",
                                              "--acuity",
                                              "--ld-max",
                                              "--ld-min",
                                              "--fov",
                                              "--scale"},
                                             "to --op linear (they are ward's)");
    return r.ok() ? cli::kExitOk : usage_error(r.error().message);
}

// The file names and formats: readable radiance in, a display format out, never over the
// input. Returns kExitOk or the exit code.
int check_files(const Options& o) {
    auto in_format = io::format_from_extension(o.input);
    if (!in_format.ok() ||
        !(*in_format == io::FileFormat::kRgbe || *in_format == io::FileFormat::kExr ||
          *in_format == io::FileFormat::kPfm)) {
        return usage_error(o.input + ": input must be .hdr, .pic, .exr or .pfm");
    }
    auto out_format = cli::check_output_extension(
        o.output, {io::FileFormat::kPng, io::FileFormat::kJpeg, io::FileFormat::kTiff});
    if (!out_format.ok()) {
        return cli::report_error(kTool, out_format.error());
    }
    if (o.bits != 8 && o.bits != 16) {
        return usage_error("--bits must be 8 or 16");
    }
    if (o.bits == 16 && *out_format == io::FileFormat::kJpeg) {
        return usage_error(o.output + ": JPEG holds 8 bits only");
    }
    // Not an input, not each other, in writable directories: before any work.
    if (auto chk =
            cli::check_outputs({{"-o", o.output}, {"--histogram-out", o.histogram_out}}, {o.input});
        !chk.ok()) {
        return cli::report_error(kTool, chk.error());
    }
    return cli::kExitOk;
}

tonemap::DisplayParams display_params(const Options& o) {
    tonemap::DisplayParams display;
    if (o.gamma) {
        display.transfer = tonemap::TransferFunction::kGamma;
        display.gamma = *o.gamma;
    }
    return display;
}

// --op linear. Returns kExitOk or the exit code.
int run_linear(const Options& o, Image&& image, Mapped* m) {
    tonemap::LinearParams lp;
    // --exposure adjusts the white point of the mode; it does not choose one (--exposure 0 is
    // the same image as no --exposure).
    lp.mode = o.range        ? tonemap::LinearMode::kLowerRange
              : o.percentile ? tonemap::LinearMode::kPercentile
                             : tonemap::LinearMode::kWholeRange;
    lp.range_fraction = o.range.value_or(1.0);
    lp.percentile = o.percentile.value_or(99.0);
    lp.exposure_stops = o.exposure.value_or(0.0);
    lp.display = display_params(o);
    lp.threads = o.threads;
    auto r = tonemap::tonemap_linear(std::move(image), lp);
    if (!r.ok()) {
        return cli::report_error(kTool, r.error().with_context(o.input));
    }
    m->image = std::move(r->image);
    m->faults = r->report.faults;
    m->plot.histogram = r->report.histogram;
    m->plot.curve = r->report.curve;
    m->plot.world_unit = "input units";
    return cli::kExitOk;
}

// --op ward, with a progress line and the operator's notes on stderr. Returns kExitOk or the
// exit code.
int run_ward(const Options& o, Image&& image, Mapped* m) {
    tonemap::WardParams ward = o.ward;
    ward.human = o.human ? tonemap::HumanVisibility::all() : o.parts;
    ward.fov_degrees = o.fov;
    ward.scale = o.scale;
    ward.display = display_params(o);
    ward.threads = o.threads;
    cli::ProgressPrinter progress(std::string(kTool) + ": mapping", o.quiet);
    auto r = tonemap::tonemap_ward(std::move(image), ward, progress.callback());
    progress.finish();
    if (!r.ok()) {
        return cli::report_error(kTool, r.error().with_context(o.input));
    }
    m->image = std::move(r->image);
    m->faults = r->report.faults;
    for (const std::string& note : r->report.notes) {
        std::cerr << kTool << ": note: " << note << "\n";
    }
    if (r->report.linear_fallback && !o.quiet) {
        std::cerr << kTool << ": note: linear mapping: " << r->report.fallback_reason << "\n";
    }
    m->plot.histogram = r->report.histogram;
    m->plot.adjusted = r->report.adjusted;
    m->plot.curve = r->report.curve_points;
    return cli::kExitOk;
}

// The display image, then the histogram plot if asked for. Returns the exit code.
int write_outputs(const Options& o, Mapped&& m) {
    io::WriteOptions wo;
    wo.bits = o.bits;
    if (auto w = io::write_image(o.output, std::move(m.image), wo); !w.ok()) {
        return cli::report_error(kTool, w.error());
    }
    if (!o.histogram_out.empty()) {
        auto picture = plot::draw_histogram_plot(m.plot);
        if (!picture.ok()) {
            return cli::report_error(kTool, picture.error().with_context(o.histogram_out));
        }
        if (auto w = io::write_image(o.histogram_out, *picture); !w.ok()) {
            return cli::report_error(kTool, w.error());
        }
    }
    return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Map a high dynamic range image to a display image (PNG, JPEG or TIFF)."};
    cli::init_app(app, kTool);
    Options o;
    add_options(app, &o);
    int rc = 0;
    if (!cli::parse(app, argc, argv, &rc)) {
        return rc;
    }
    Op op = Op::kWard;
    if (rc = choose_operator(app, o, &op); rc != cli::kExitOk) {
        return rc;
    }
    const cli::ThreadLimit threads(kTool, o.threads, o.quiet);
    o.threads = threads.threads();
    if (rc = check_files(o); rc != cli::kExitOk) {
        return rc;
    }
    auto image = io::read_image(o.input);
    if (!image.ok()) {
        return cli::report_error(kTool, image.error());
    }
    Mapped m;
    rc = op == Op::kLinear ? run_linear(o, std::move(*image), &m)
                           : run_ward(o, std::move(*image), &m);
    if (rc != cli::kExitOk) {
        return rc;
    }
    if (m.faults.total() > 0) {
        std::cerr << kTool << ": warning: " << o.input << ": " << m.faults.to_string() << "\n";
    }
    return write_outputs(o, std::move(m));
}
