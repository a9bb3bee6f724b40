// SPDX-License-Identifier: MIT
// hdr-convert: converts between image formats by extension and inspects files (--info).
//
//   hdr-convert IN OUT [--exr-compression NAME] [--half | --float] [--bits 8|16]
//   hdr-convert --info IN
//   hdr-convert PROBE_IN PROBE_OUT --to-latlong | --to-angular [--probe-width W]
//
// LDR files (PNG, JPEG, TIFF) hold sRGB-encoded code values: they are linearised on reading
// and encoded on writing (--ldr-transfer linear keeps code values as they are).
//
// The flow is read -> (optional transforms) -> write; a transform such as a projection change
// slots in as one more step in convert() with its own flag.

#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "hdr/core/image_stats.h"
#include "hdr/io/exif.h"
#include "hdr/io/image_io.h"
#include "hdr/pipeline/ldr_transfer.h"
#include "hdr/render/light_probe.h"

#include "common/cli.h"
#include "common/options.h"
#include "common/outputs.h"
#include "common/resources.h"

namespace {

constexpr const char* kTool = "hdr-convert";

struct Options {
    std::string input;
    std::string output;
    bool info = false;
    std::string exr_compression = "zip";
    bool half = false;
    bool full_float = false;
    int bits = 8;
    int jpeg_quality = 95;
    std::vector<std::string> given;  // the format options on the command line, to refuse
                                     // those that do not apply to the output's format
    bool to_latlong = false;
    bool to_angular = false;
    int probe_width = 0;
    std::string ldr_transfer = "srgb";
    bool quiet = false;
    int threads = 0;
};

/// --ldr-transfer: how LDR code values relate to linear light.
hdr::Result<hdr::tonemap::DisplayParams> ldr_display(const Options& o) {
    static const hdr::cli::EnumTable<hdr::tonemap::TransferFunction> kTransfers(
        "LDR transfer",
        {{"srgb", hdr::tonemap::TransferFunction::kSrgb},
         {"linear", hdr::tonemap::TransferFunction::kLinear}});
    HDR_ASSIGN_OR_RETURN(const hdr::tonemap::TransferFunction t, kTransfers.lookup(o.ldr_transfer));
    hdr::tonemap::DisplayParams d;
    d.transfer = t;
    return d;
}

const char* channel_name(int channels, int c) {
    static const char* kRgba[] = {"R", "G", "B", "A"};
    if (channels == 1) {
        return "Y";
    }
    return c < 4 ? kRgba[c] : "?";
}

/// The exposure a photograph's EXIF records (time, f-number, ISO), when it records any.
void print_exposure(const std::string& path) {
    const hdr::Result<hdr::io::ExposureInfo> info = hdr::io::read_exposure_info(path);
    if (!info.ok() || (!info->exposure_time && !info->f_number && !info->iso)) {
        return;
    }
    std::cout << "exif:\n";
    if (info->exposure_time) {
        const double t = *info->exposure_time;
        std::cout << "  exposure time = " << t << " s";
        if (t < 1.0) {
            std::cout << " (1/" << std::setprecision(4) << 1.0 / t << ")";
        }
        std::cout << std::setprecision(6) << "\n";
    }
    if (info->f_number) {
        std::cout << "  f-number = " << *info->f_number << "\n";
    }
    if (info->iso) {
        std::cout << "  ISO = " << *info->iso << " (" << info->iso_tag << ")\n";
    }
    if (info->exposure_time && info->iso && info->f_number) {
        // H = t · ISO / N² (hdr/io/exif.h), the quantity hdr-merge compares between frames.
        hdr::Result<double> h =
            hdr::io::exposure_value(*info->exposure_time, *info->iso, *info->f_number);
        if (h.ok()) {
            std::cout << "  exposure value t*ISO/N^2 = " << *h << "\n";
        }
    }
}

/// Prints what a person wants to know about a file: to stdout, one fact per line.
void print_info(const std::string& path, const hdr::Image& image) {
    const hdr::Result<hdr::io::FileFormat> format = hdr::io::format_from_extension(path);
    std::cout << "file:     " << path << "\n"
              << "format:   " << (format.ok() ? hdr::io::to_string(*format) : "unknown") << "\n"
              << "size:     " << image.width() << " x " << image.height() << "\n"
              << "channels: " << image.channels() << "\n";
    if (!image.metadata().empty()) {
        std::cout << "metadata:\n";
        for (const auto& [key, value] : image.metadata().entries()) {
            std::cout << "  " << key << " = " << value << "\n";
        }
    }
    if (format.ok() &&
        (*format == hdr::io::FileFormat::kJpeg || *format == hdr::io::FileFormat::kTiff ||
         *format == hdr::io::FileFormat::kPng)) {
        print_exposure(path);
    }
    const std::vector<hdr::ChannelStats> stats = hdr::compute_channel_stats(image);
    std::cout << std::left << std::setw(9) << "channel" << std::right << std::setw(14) << "min"
              << std::setw(14) << "max" << std::setw(14) << "mean" << std::setw(11) << "negative"
              << std::setw(8) << "nan" << std::setw(8) << "inf"
              << "\n";
    for (size_t c = 0; c < stats.size(); ++c) {
        const hdr::ChannelStats& s = stats[c];
        std::cout << std::left << std::setw(9)
                  << channel_name(image.channels(), static_cast<int>(c)) << std::right
                  << std::setprecision(6) << std::setw(14) << s.min << std::setw(14) << s.max
                  << std::setw(14) << s.mean << std::setw(11) << s.negative << std::setw(8) << s.nan
                  << std::setw(8) << s.inf << "\n";
    }
}

/// Builds the library's write options from the flags (names are checked by the library).
hdr::Result<hdr::io::WriteOptions> write_options(const Options& o) {
    hdr::Result<hdr::io::ExrCompression> compression =
        hdr::io::parse_exr_compression(o.exr_compression);
    if (!compression.ok()) {
        return compression.error();
    }
    hdr::io::WriteOptions w;
    w.exr_compression = *compression;
    if (o.half || o.full_float) {
        w.half = o.half;  // else half when every value fits, float otherwise (image_io.h)
    }
    w.bits = o.bits;
    w.jpeg_quality = o.jpeg_quality;
    HDR_RETURN_IF_ERROR(w.validate());
    return w;
}

/// Refuses format options that the output's format would ignore (a flag acts or is refused).
int check_format_options(const Options& o, hdr::io::FileFormat f) {
    using hdr::io::FileFormat;
    for (const std::string& flag : o.given) {
        const bool applies = flag == "--bits" ? f == FileFormat::kPng || f == FileFormat::kTiff
                             : flag == "--jpeg-quality"
                                 ? f == FileFormat::kJpeg
                                 : f == FileFormat::kExr;  // --half, --float, compression
        if (!applies) {
            std::cerr << kTool << ": error: " << flag << " does not apply to "
                      << hdr::io::to_string(f) << " output (" << o.output << ")\n";
            return hdr::cli::kExitUsage;
        }
    }
    return hdr::cli::kExitOk;
}

int run(const Options& o) {
    if (o.output.empty() && !o.info) {
        std::cerr << kTool << ": error: give an output file (or --info to inspect the input)\n";
        return hdr::cli::kExitUsage;
    }
    hdr::Result<hdr::io::WriteOptions> wopts = write_options(o);
    if (!wopts.ok()) {
        return hdr::cli::report_error(kTool, wopts.error());
    }
    if (!o.output.empty()) {
        // Check the output before reading anything: fail fast and never touch the input.
        if (hdr::Result<void> r = hdr::cli::check_outputs({{"output", o.output}}, {o.input});
            !r.ok()) {
            return hdr::cli::report_error(kTool, r.error());
        }
        hdr::Result<hdr::io::FileFormat> f = hdr::io::format_from_extension(o.output);
        if (!f.ok()) {
            // A bad output name is a usage error (exit 1), as in every tool.
            return hdr::cli::report_error(
                kTool, hdr::Error{hdr::ErrorCode::kInvalidArgument, f.error().message});
        }
        if (int rc = check_format_options(o, *f); rc != hdr::cli::kExitOk) {
            return rc;
        }
    } else if (!o.given.empty()) {
        std::cerr << kTool << ": error: " << o.given.front() << " needs an output file\n";
        return hdr::cli::kExitUsage;
    }
    hdr::Result<hdr::tonemap::DisplayParams> display = ldr_display(o);
    if (!display.ok()) {
        return hdr::cli::report_error(kTool, display.error().with_context("--ldr-transfer"));
    }
    hdr::Result<hdr::Image> image = hdr::io::read_image(o.input);
    if (!image.ok()) {
        return hdr::cli::report_error(kTool, image.error());
    }
    if (o.info) {
        print_info(o.input, *image);  // the values as stored
    }
    if (o.output.empty()) {
        return hdr::cli::kExitOk;
    }
    if (hdr::Result<hdr::io::FileFormat> f = hdr::io::format_from_extension(o.input);
        f.ok() && hdr::pipeline::is_ldr_format(*f)) {
        image = hdr::pipeline::decode_ldr_values(std::move(*image), *display);
    }
    if (o.to_latlong || o.to_angular) {
        // Light-probe re-projection (the mapping of the input is implied by its shape).
        hdr::Result<hdr::render::ProbeMapping> from =
            hdr::render::probe_mapping_from_shape(*image, o.input);
        if (!from.ok()) {
            return hdr::cli::report_error(kTool, from.error());
        }
        auto to = o.to_latlong ? hdr::render::ProbeMapping::kLatLong
                               : hdr::render::ProbeMapping::kAngular;
        const int width = o.probe_width > 0 ? o.probe_width
                                            : hdr::render::default_probe_width(image->height(), to);
        if (hdr::Result<void> m =
                hdr::cli::check_memory("--probe-width " + std::to_string(width),
                                       hdr::render::probe_conversion_bytes(to, width));
            !m.ok()) {
            return hdr::cli::report_error(kTool, m.error());
        }
        hdr::cli::ProgressPrinter progress(std::string(kTool) + ": re-projecting", o.quiet);
        hdr::Result<hdr::Image> converted =
            hdr::render::convert_probe(*image, *from, to, width, progress.callback());
        progress.finish();
        if (!converted.ok()) {
            return hdr::cli::report_error(kTool, converted.error().with_context(o.input));
        }
        converted->metadata() = image->metadata();
        image = std::move(converted);
    }
    hdr::io::WriteReport report;
    if (hdr::Result<void> w =
            hdr::pipeline::write_image_encoded(o.output, *image, *wopts, *display, &report);
        !w.ok()) {
        return hdr::cli::report_error(kTool, w.error());
    }
    for (const std::string& n : report.notes) {
        std::cerr << kTool << ": " << o.output << ": " << n << "\n";
    }
    return hdr::cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Convert between HDR image formats by file extension (.hdr/.pic/.rgbe, .exr, .pfm, "
        ".png, .jpg, .tif), keeping metadata where the target can hold it; or inspect a file "
        "with --info. LDR files (PNG, JPEG, TIFF) are sRGB: linearised on reading, encoded on "
        "writing (values in [0, 1], clamped); --ldr-transfer linear keeps code values. Values a "
        "format cannot hold are clamped or flushed as documented, with a note; EXR is half when "
        "every value fits, else 32-bit float. Format options that do not apply to the output are "
        "refused."};
    hdr::cli::init_app(app, kTool);
    Options o;
    app.add_option("input", o.input, "Input image")->required();
    app.add_option("output", o.output, "Output image (format from its extension)");
    app.add_flag("--info",
                 o.info,
                 "Print size, channels, format, metadata and per-channel "
                 "min/max/mean and negative/NaN/inf counts to stdout");
    app.add_option("--exr-compression",
                   o.exr_compression,
                   "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab");
    auto* half = app.add_flag("--half",
                              o.half,
                              "EXR: 16-bit half floats, values past 65504 clamped (default: half "
                              "when every value fits, else 32-bit float, and a note)");
    app.add_flag("--float", o.full_float, "EXR: 32-bit floats")->excludes(half);
    app.add_option("--bits", o.bits, "PNG/TIFF output: 8 or 16 bits per channel");
    app.add_option("--jpeg-quality", o.jpeg_quality, "JPEG output quality, 1..100");
    auto* latlong = app.add_flag("--to-latlong",
                                 o.to_latlong,
                                 "Re-project an angular-map light probe to lat-long (filtered)");
    app.add_flag("--to-angular",
                 o.to_angular,
                 "Re-project a lat-long light probe to an angular map (filtered)")
        ->excludes(latlong);
    app.add_option("--probe-width",
                   o.probe_width,
                   "Width of the re-projected probe (0: keep the input's resolution; at most " +
                       std::to_string(hdr::render::kMaxProbeUpsampling) + "x that)")
        ->check(hdr::cli::at_least(0));
    app.add_option("--ldr-transfer",
                   o.ldr_transfer,
                   "How LDR (PNG, JPEG, TIFF) code values encode light: srgb (decoded on "
                   "reading, encoded on writing) or linear (code values kept as they are)");
    hdr::cli::add_quiet_flag(app, &o.quiet);
    hdr::cli::add_threads_option(app, &o.threads);
    int exit_code = 0;
    if (!hdr::cli::parse(app, argc, argv, &exit_code)) {
        return exit_code;
    }
    // A flag acts or is refused: --probe-width sets the size of a re-projection only.
    if (hdr::Result<void> r =
            hdr::cli::refuse_given(app, {"--probe-width"}, "without --to-latlong or --to-angular");
        !r.ok() && !o.to_latlong && !o.to_angular) {
        return hdr::cli::report_error(kTool, r.error());
    }
    const hdr::cli::ThreadLimit threads(kTool, o.threads, o.quiet);
    for (const char* flag :
         {"--exr-compression", "--half", "--float", "--bits", "--jpeg-quality"}) {
        if (app.count(flag) > 0) {
            o.given.emplace_back(flag);
        }
    }
    return run(o);
}
