// SPDX-License-Identifier: MIT
// tone-map: map a radiance map (.hdr, .exr, .pfm) to an 8/16-bit display image.
//
//   tone-map [options] IN.{hdr,exr,pfm} -o OUT.{png,jpg,tif,exr}
//
// Thin wrapper: parses flags into hdr::tonemap params, calls the library, writes with io.

#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hdr/io/image_io.h"
#include "hdr/io/png_rows.h"
#include "hdr/io/rgbe_rows.h"
#include "hdr/plot/histogram_plot.h"
#include "hdr/tonemap/linear.h"
#include "hdr/tonemap/ward_histogram.h"
#include "hdr/tonemap/ward_rows.h"

#include "common/cli.h"
#include "common/options.h"
#include "common/outputs.h"
#include "common/resources.h"

namespace {

using namespace hdr;

constexpr const char* kTool = "tone-map";

enum class Op { kLinear, kWard };

// The display and pcond-compatibility flags (issue #19), kept apart from the others.
struct DisplayOptions {
    std::string display = "srgb";  // --display
    bool display_given = false;
    bool ld_max_given = false;
    bool ld_min_given = false;
    bool bits_given = false;
    bool pcond_compat = false;   // --pcond-compat
    std::string gamut = "clip";  // --gamut
    bool gamut_given = false;
};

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
    bool in_memory = false;  // --in-memory
    std::string histogram_out;
    int threads = 0;
    bool quiet = false;
    DisplayOptions disp;
};

// What an operator produced: the display image, the input's faults, the histogram plot's data.
struct Mapped {
    Image image;  // empty when the output was written band by band
    bool written = false;
    tonemap::InputFaults faults;
    plot::HistogramPlotData plot;
};

int usage_error(const std::string& msg) {
    std::cerr << kTool << ": error: " << msg << "\n";
    return cli::kExitUsage;
}

// --display, --pcond-compat and --gamut.
void add_display_options(CLI::App& app, DisplayOptions* d) {
    app.add_option("--display",
                   d->display,
                   "display: srgb, p3 (Display P3), rec2100-pq or rec2100-hlg (BT.2100 HDR; "
                   "ward only; default --ld-max 1000 --ld-min 0.05, 16 bits)");
    app.add_flag("--pcond-compat",
                 d->pcond_compat,
                 "ward: Radiance pcond's choices where it departs from the paper (README)");
    app.add_option("--gamut",
                   d->gamut,
                   "ward: colours beyond the display: clip (each channel, as pcond) or desaturate");
}

// Declares the flags, bound to `o`.
void add_options(CLI::App& app, Options* o) {
    app.add_option("input", o->input, "input radiance map (.hdr, .exr, .pfm)")->required();
    app.add_option("-o,--output", o->output, "output display image (.png, .jpg, .tif, .exr)")
        ->required();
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
    app.add_flag("--in-memory",
                 o->in_memory,
                 "ward, .hdr to .png: read the whole picture first (same output, about 12 bytes "
                 "a pixel more memory) instead of three passes over the file in bands");
    app.add_option("--histogram-out",
                   o->histogram_out,
                   "also write a PNG of the luminance histogram and the mapping curve");
    cli::add_threads_option(app, &o->threads);
    cli::add_quiet_flag(app, &o->quiet);
    range_opt->excludes(pct_opt);
    add_display_options(app, &o->disp);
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
                                              "--scale",
                                              "--pcond-compat",
                                              "--gamut",
                                              "--in-memory"},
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
        o.output,
        {io::FileFormat::kPng, io::FileFormat::kJpeg, io::FileFormat::kTiff, io::FileFormat::kExr});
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

// The --display names.
const cli::EnumTable<tonemap::DisplayParams>& display_table() {
    using tonemap::DisplayPrimaries;
    using tonemap::TransferFunction;
    static const cli::EnumTable<tonemap::DisplayParams> table(
        "display",
        {{"srgb", {TransferFunction::kSrgb, 2.2, DisplayPrimaries::kRec709}},
         {"p3", {TransferFunction::kSrgb, 2.2, DisplayPrimaries::kDisplayP3}},
         {"rec2100-pq", {TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020}},
         {"rec2100-hlg", {TransferFunction::kHlg, 2.2, DisplayPrimaries::kRec2020}}});
    return table;
}

bool hdr_display(const Options& o) {
    return o.disp.display == "rec2100-pq" || o.disp.display == "rec2100-hlg";
}

// The display flags against the operator and the output file; fills in the HDR displays'
// defaults (--ld-max 1000 cd/m² and --ld-min 0.05 cd/m², the UHD Alliance's "Ultra HD Premium"
// LCD peak and black, and 16 bits). Returns kExitOk or the exit code.
int check_display_options(Op op, Options* o) {
    if (auto d = display_table().lookup(o->disp.display); !d.ok()) {
        return usage_error(d.error().message);
    }
    if (o->disp.gamut != "clip" && o->disp.gamut != "desaturate") {
        return usage_error("--gamut must be clip or desaturate, not '" + o->disp.gamut + "'");
    }
    if (op == Op::kLinear && hdr_display(*o)) {
        return usage_error("--display " + o->disp.display +
                           " needs --op ward (the linear operator knows no display luminance)");
    }
    if (o->gamma && o->disp.display != "srgb") {
        return usage_error("--gamma replaces sRGB's curve: it does not apply to --display " +
                           o->disp.display);
    }
    auto out_format = io::format_from_extension(o->output);
    const bool exr = out_format.ok() && *out_format == io::FileFormat::kExr;
    if (exr && o->disp.bits_given) {
        return usage_error("--bits does not apply to .exr output (half floats)");
    }
    if (hdr_display(*o)) {
        if (out_format.ok() && *out_format == io::FileFormat::kJpeg) {
            return usage_error(o->output + ": --display " + o->disp.display +
                               " needs 16 bits: write .png, .tif or .exr");
        }
        if (!o->disp.bits_given) {
            o->bits = 16;
        }
        if (!o->disp.ld_max_given) {
            o->ward.ld_max = 1000.0;
        }
        if (!o->disp.ld_min_given) {
            o->ward.ld_min = 0.05;
        }
    }
    return cli::kExitOk;
}

tonemap::DisplayParams display_params(const Options& o) {
    auto d = display_table().lookup(o.disp.display);
    tonemap::DisplayParams display = d.ok() ? *d : tonemap::DisplayParams{};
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
tonemap::WardParams ward_params(const Options& o) {
    tonemap::WardParams ward = o.ward;
    ward.human = o.human ? tonemap::HumanVisibility::all() : o.parts;
    ward.fov_degrees = o.fov;
    ward.scale = o.scale;
    ward.display = display_params(o);
    ward.threads = o.threads;
    if (o.disp.pcond_compat) {
        ward.compat = tonemap::WardCompat::pcond();
    }
    ward.gamut = o.disp.gamut == "desaturate" ? tonemap::GamutMapping::kDesaturate
                                              : tonemap::GamutMapping::kClip;
    return ward;
}

// The operator's notes on stderr and the histogram plot's data.
void take_ward_report(const Options& o, const tonemap::WardReport& report, Mapped* m) {
    m->faults = report.faults;
    for (const std::string& note : report.notes) {
        std::cerr << kTool << ": note: " << note << "\n";
    }
    if (report.linear_fallback && !o.quiet) {
        std::cerr << kTool << ": note: linear mapping: " << report.fallback_reason << "\n";
    }
    m->plot.histogram = report.histogram;
    m->plot.adjusted = report.adjusted;
    m->plot.curve = report.curve_points;
}

// --op ward with the picture in memory, with a progress line. Returns kExitOk or the exit code.
int run_ward(const Options& o, Image&& image, Mapped* m) {
    cli::ProgressPrinter progress(std::string(kTool) + ": mapping", o.quiet);
    auto r = tonemap::tonemap_ward(std::move(image), ward_params(o), progress.callback());
    progress.finish();
    if (!r.ok()) {
        return cli::report_error(kTool, r.error().with_context(o.input));
    }
    m->image = std::move(r->image);
    take_ward_report(o, r->report, m);
    return cli::kExitOk;
}

// True when --op ward maps `o.input` (RGBE) to `o.output` (PNG) band by band (issue #20: the
// memory of a few bands instead of the picture; ward_rows.h).
bool streams(Op op, const Options& o) {
    auto in = io::format_from_extension(o.input);
    auto out = io::format_from_extension(o.output);
    return op == Op::kWard && !o.in_memory && in.ok() && *in == io::FileFormat::kRgbe && out.ok() &&
           *out == io::FileFormat::kPng;
}

// --op ward from an RGBE file to a PNG file in bands: io::RgbeRowReader in, io::write_png_rows
// out. `*opened` is false when the file cannot be read by rows (its scanlines are not rows
// top first): the caller then reads it whole. Returns kExitOk or the exit code.
int run_ward_streamed(const Options& o, Mapped* m, bool* opened) {
    auto reader = io::RgbeRowReader::open(o.input);
    *opened = reader.ok() || reader.error().code != ErrorCode::kUnsupported;
    if (!reader.ok()) {
        return *opened ? cli::report_error(kTool, reader.error()) : cli::kExitOk;
    }
    tonemap::RowSource source;
    source.width = reader->width();
    source.height = reader->height();
    source.metadata = reader->metadata();
    source.read = [&](int y, std::span<float> rows) -> Result<void> {
        if (y == 0 && reader->next_row() != 0) {
            HDR_RETURN_IF_ERROR(reader->rewind());
        }
        return reader->read_rows(rows);
    };
    io::PngRowsInfo info{source.width, source.height, 3, o.bits};
    cli::ProgressPrinter progress(std::string(kTool) + ": mapping", o.quiet);
    Result<tonemap::WardReport> report = tonemap::WardReport{};
    Result<void> written = io::write_png_rows(o.output, info, [&](io::PngRowWriter& png) {
        tonemap::RowSink sink;
        sink.begin = [&](const Metadata& encoding) { return png.begin(encoding); };
        sink.write = [&](int, std::span<const float> rows) { return png.write_rows(rows); };
        report = tonemap::tonemap_ward_rows(source, sink, ward_params(o), {}, progress.callback());
        return report.ok() ? Result<void>{} : Result<void>(report.error());
    });
    progress.finish();
    if (!report.ok()) {
        return cli::report_error(kTool, report.error().with_context(o.input));
    }
    if (!written.ok()) {
        return cli::report_error(kTool, written.error());
    }
    take_ward_report(o, *report, m);
    m->written = true;
    return cli::kExitOk;
}

// The display image, then the histogram plot if asked for. Returns the exit code.
int write_outputs(const Options& o, Mapped&& m) {
    io::WriteOptions wo;
    wo.bits = o.bits;
    if (!m.written) {
        if (auto w = io::write_image(o.output, std::move(m.image), wo); !w.ok()) {
            return cli::report_error(kTool, w.error());
        }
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
    CLI::App app{
        "Map a high dynamic range image to a display image (PNG, JPEG, TIFF; EXR for HDR "
        "displays)."};
    cli::init_app(app, kTool);
    Options o;
    add_options(app, &o);
    int rc = 0;
    if (!cli::parse(app, argc, argv, &rc)) {
        return rc;
    }
    o.disp.display_given = app.count("--display") > 0;
    o.disp.ld_max_given = app.count("--ld-max") > 0;
    o.disp.ld_min_given = app.count("--ld-min") > 0;
    o.disp.bits_given = app.count("--bits") > 0;
    o.disp.gamut_given = app.count("--gamut") > 0;
    Op op = Op::kWard;
    if (rc = choose_operator(app, o, &op); rc != cli::kExitOk) {
        return rc;
    }
    if (rc = check_display_options(op, &o); rc != cli::kExitOk) {
        return rc;
    }
    const cli::ThreadLimit threads(kTool, o.threads, o.quiet);
    o.threads = threads.threads();
    if (rc = check_files(o); rc != cli::kExitOk) {
        return rc;
    }
    Mapped m;
    bool opened = false;
    if (streams(op, o)) {
        if (rc = run_ward_streamed(o, &m, &opened); rc != cli::kExitOk) {
            return rc;
        }
    }
    if (!opened) {
        auto image = io::read_radiance_image(o.input);
        if (!image.ok()) {
            return cli::report_error(kTool, image.error());
        }
        rc = op == Op::kLinear ? run_linear(o, std::move(*image), &m)
                               : run_ward(o, std::move(*image), &m);
        if (rc != cli::kExitOk) {
            return rc;
        }
    }
    if (m.faults.total() > 0) {
        std::cerr << kTool << ": warning: " << o.input << ": " << m.faults.to_string() << "\n";
    }
    return write_outputs(o, std::move(m));
}
