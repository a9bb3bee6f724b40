// SPDX-License-Identifier: MIT
// tone-map: map a radiance map (.hdr, .exr, .pfm) to an 8/16-bit display image.
//
//   tone-map [options] IN.{hdr,exr,pfm} -o OUT.{png,jpg,tif}
//
// Thin wrapper: parses flags into hdr::tonemap params, calls the library, writes with io.

#include <iostream>
#include <optional>
#include <string>

#include "hdr/io/image_io.h"
#include "hdr/plot/histogram_plot.h"
#include "hdr/tonemap/linear.h"
#include "hdr/tonemap/ward_histogram.h"

#include "common/cli.h"

namespace {

constexpr const char* kTool = "tone-map";

enum class Op { kLinear, kWard };

int usage_error(const std::string& msg) {
    std::cerr << kTool << ": error: " << msg << "\n";
    return hdr::cli::kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace hdr;
    CLI::App app{"Map a high dynamic range image to a display image (PNG, JPEG or TIFF)."};
    cli::init_app(app, kTool);

    std::string input;
    std::string output;
    std::string op_name = "ward";
    std::optional<double> range;
    std::optional<double> percentile;
    std::optional<double> exposure;
    bool human = false;
    tonemap::HumanVisibility parts;
    tonemap::WardParams ward;
    std::optional<double> fov;
    std::optional<double> scale;
    std::optional<double> gamma;
    int bits = 8;
    std::string histogram_out;
    int threads = 0;
    bool quiet = false;

    app.add_option("input", input, "input radiance map (.hdr, .exr, .pfm)")->required();
    app.add_option("-o,--output", output, "output display image (.png, .jpg, .tif)")->required();
    auto* op_opt = app.add_option("--op", op_name, "operator: linear or ward");
    auto* range_opt = app.add_option(
        "--range",
        range,
        "linear: map the lower fraction F of [0, max luminance] linearly, clip the rest");
    auto* pct_opt = app.add_option(
        "--percentile", percentile, "linear: map the P-th luminance percentile to white");
    app.add_option("--exposure", exposure, "linear: exposure adjustment in stops");
    app.add_flag("--human", human, "ward: the whole human visibility model (all four below)");
    app.add_flag("--contrast", parts.contrast, "ward: human contrast sensitivity (tvi ceiling)");
    app.add_flag("--glare", parts.glare, "ward: veiling glare from bright sources");
    app.add_flag("--color-loss", parts.color_loss, "ward: scotopic loss of colour in the dark");
    app.add_flag("--acuity", parts.acuity, "ward: loss of visual acuity in the dark");
    app.add_option("--ld-max", ward.ld_max, "ward: display white luminance, cd/m2");
    app.add_option("--ld-min", ward.ld_min, "ward: darkest usable display luminance, cd/m2");
    app.add_option(
        "--fov", fov, "ward: horizontal field of view, degrees (default: VIEW, else 40)");
    app.add_option("--scale", scale, "ward: cd/m2 per unit pixel luminance (default 179)");
    app.add_option("--gamma", gamma, "encode with a pure power 1/G instead of sRGB");
    app.add_option("--bits", bits, "bits per channel of the output: 8 or 16");
    app.add_option("--histogram-out",
                   histogram_out,
                   "also write a PNG of the luminance histogram and the mapping curve");
    app.add_option("--threads", threads, "worker threads (0 = all)");
    app.add_flag("-q,--quiet", quiet, "no progress output");
    range_opt->excludes(pct_opt);
    int rc = 0;
    if (!cli::parse(app, argc, argv, &rc)) {
        return rc;
    }

    const cli::EnumTable<Op> ops("operator", {{"linear", Op::kLinear}, {"ward", Op::kWard}});
    auto op_lookup = ops.lookup(op_name);
    if (!op_lookup.ok()) {
        return usage_error(op_lookup.error().message);
    }
    Op op = *op_lookup;
    const bool linear_opts = range || percentile || exposure;
    const bool ward_opts = human || parts.any() || fov || scale || app.count("--ld-max") > 0 ||
                           app.count("--ld-min") > 0;
    if (linear_opts && op_opt->count() == 0) {
        op = Op::kLinear;  // as pcond -e: an exposure or range implies the linear operator
    }
    if (op == Op::kWard && linear_opts) {
        return usage_error("--range, --percentile and --exposure need --op linear");
    }
    if (op == Op::kLinear && ward_opts) {
        return usage_error(
            "--human, --contrast, --glare, --color-loss, --acuity, --ld-*, --fov "
            "and --scale need --op ward");
    }
    auto in_format = io::format_from_extension(input);
    if (!in_format.ok() ||
        !(*in_format == io::FileFormat::kRgbe || *in_format == io::FileFormat::kExr ||
          *in_format == io::FileFormat::kPfm)) {
        return usage_error(input + ": input must be .hdr, .pic, .exr or .pfm");
    }
    auto out_format = io::format_from_extension(output);
    if (!out_format.ok() ||
        !(*out_format == io::FileFormat::kPng || *out_format == io::FileFormat::kJpeg ||
          *out_format == io::FileFormat::kTiff)) {
        return usage_error(output + ": output must be .png, .jpg or .tif");
    }
    if (bits != 8 && bits != 16) {
        return usage_error("--bits must be 8 or 16");
    }
    if (bits == 16 && *out_format == io::FileFormat::kJpeg) {
        return usage_error(output + ": JPEG holds 8 bits only");
    }
    std::vector<std::string> inputs{input};
    for (const std::string& out : {output, histogram_out}) {
        if (out.empty()) {
            continue;
        }
        if (auto chk = cli::check_not_input(out, inputs); !chk.ok()) {
            return cli::report_error(kTool, chk.error());
        }
    }
    if (!histogram_out.empty() && histogram_out == output) {
        return usage_error("--histogram-out must differ from --output");
    }

    tonemap::DisplayParams display;
    if (gamma) {
        display.transfer = tonemap::TransferFunction::kGamma;
        display.gamma = *gamma;
    }

    auto image = io::read_image(input);
    if (!image.ok()) {
        return cli::report_error(kTool, image.error());
    }

    Image mapped;
    tonemap::InputFaults faults;
    plot::HistogramPlotData plot;
    if (op == Op::kLinear) {
        tonemap::LinearParams lp;
        lp.mode = range        ? tonemap::LinearMode::kLowerRange
                  : percentile ? tonemap::LinearMode::kPercentile
                  : exposure   ? tonemap::LinearMode::kExposure
                               : tonemap::LinearMode::kWholeRange;
        lp.range_fraction = range.value_or(1.0);
        lp.percentile = percentile.value_or(99.0);
        lp.exposure_stops = exposure.value_or(0.0);
        lp.display = display;
        lp.threads = threads;
        auto r = tonemap::tonemap_linear(std::move(*image), lp);
        if (!r.ok()) {
            return cli::report_error(kTool, r.error().with_context(input));
        }
        mapped = std::move(r->image);
        faults = r->report.faults;
        plot.histogram = r->report.histogram;
        plot.curve = r->report.curve;
        plot.world_unit = "input units";
    } else {
        ward.human = human ? tonemap::HumanVisibility::all() : parts;
        ward.fov_degrees = fov;
        ward.scale = scale;
        ward.display = display;
        ward.threads = threads;
        cli::ProgressPrinter progress("tone-map", quiet);
        ward.progress = progress.callback();
        auto r = tonemap::tonemap_ward(std::move(*image), ward);
        progress.finish();
        if (!r.ok()) {
            return cli::report_error(kTool, r.error().with_context(input));
        }
        mapped = std::move(r->image);
        faults = r->report.faults;
        for (const std::string& note : r->report.notes) {
            std::cerr << kTool << ": note: " << note << "\n";
        }
        if (r->report.linear_fallback && !quiet) {
            std::cerr << kTool << ": note: linear mapping: " << r->report.fallback_reason << "\n";
        }
        plot.histogram = r->report.histogram;
        plot.adjusted = r->report.adjusted;
        plot.curve = r->report.curve_points;
    }
    if (faults.total() > 0) {
        std::cerr << kTool << ": warning: " << input << ": " << faults.total()
                  << " bad pixels replaced by 0 (" << faults.to_string() << ")\n";
    }

    io::WriteOptions wo;
    wo.bits = bits;
    if (auto w = io::write_image(output, std::move(mapped), wo); !w.ok()) {
        return cli::report_error(kTool, w.error());
    }
    if (!histogram_out.empty()) {
        auto picture = plot::draw_histogram_plot(plot);
        if (!picture.ok()) {
            return cli::report_error(kTool, picture.error().with_context(histogram_out));
        }
        if (auto w = io::write_image(histogram_out, *picture); !w.ok()) {
            return cli::report_error(kTool, w.error());
        }
    }
    return cli::kExitOk;
}
