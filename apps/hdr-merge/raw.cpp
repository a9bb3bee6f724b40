// SPDX-License-Identifier: MIT
#include "raw.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "common/options.h"

namespace hdr_merge {

void add_raw_options(CLI::App& app, RawOptions* o) {
    app.add_option("--wb",
                   o->wb,
                   "raw frames: white balance, as-shot (the first frame's), daylight (from the "
                   "colour matrix), none, or multipliers R,G,B")
        ->capture_default_str();
    app.add_option("--demosaic",
                   o->demosaic,
                   "raw frames: LibRaw's demosaicing, linear, vng, ppg, ahd, dcb, dht or aahd")
        ->capture_default_str();
}

hdr::Result<void> check_raw_flags(const CLI::App& app, const RawOptions& o, bool raw) {
    if (!raw) {
        return hdr::cli::refuse_given(
            app, {"--wb", "--demosaic"}, "to JPEG/PNG/TIFF frames (only to raw files)");
    }
    HDR_RETURN_IF_ERROR(hdr::cli::refuse_given(
        app,
        {"--linear",
         "--response-in",
         "--response-out",
         "--plot",
         "--samples",
         "--lambda",
         "--cross-channel",
         "--no-refine",
         "--weight",
         "--mean",
         "--equal-frame-weights",
         "--weights-out"},
        "to raw frames (their data is linear: no response is recovered or used, and the merge "
        "weighs samples by their noise, hdr/merge/linear_merge.h)"));
    HDR_RETURN_IF_ERROR(hdr::cli::refuse_given(
        app,
        {"--align",
         "--align-model",
         "--no-align-check",
         "--deghost",
         "--reference",
         "--ghost-mask"},
        "to raw frames yet (alignment and deghosting work on JPEG/PNG/TIFF stacks; raw stacks "
        "are merged as shot, not checked for misalignment)"));
    HDR_RETURN_IF_ERROR(hdr::cli::refuse_given(
        app, {"--times"}, "to raw frames (their exposure comes from their metadata)"));
    if (auto wb = hdr::io::parse_white_balance(o.wb); !wb.ok()) {
        return wb.error().with_context("--wb");
    }
    if (auto d = hdr::io::parse_demosaic(o.demosaic); !d.ok()) {
        return d.error().with_context("--demosaic");
    }
    return {};
}

hdr::pipeline::RawStackParams raw_params(const RawOptions& o, int threads) {
    hdr::pipeline::RawStackParams p;
    p.white_balance = *hdr::io::parse_white_balance(o.wb);
    p.read.demosaic = *hdr::io::parse_demosaic(o.demosaic);
    p.merge.threads = threads;
    return p;
}

std::vector<std::string> raw_notes(const hdr::pipeline::RawStackResult& r,
                                   const std::vector<std::string>& images) {
    std::vector<std::string> lines = r.notes;
    std::ostringstream s;
    s << std::setprecision(4) << "raw: " << r.infos[0].make << " " << r.infos[0].model
      << ", white balance " << r.white_balance[0] << "," << r.white_balance[1] << ","
      << r.white_balance[2] << ", LibRaw rgb_cam to Rec.709; clipped CFA sites:";
    for (size_t k = 0; k < images.size() && k < r.infos.size(); ++k) {
        s << (k ? ", " : " ") << std::filesystem::path(images[k]).filename().string() << " "
          << r.infos[k].clipped_sites;
    }
    lines.push_back(s.str());
    return lines;
}

}  // namespace hdr_merge
