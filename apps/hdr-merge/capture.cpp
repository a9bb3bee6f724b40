// SPDX-License-Identifier: MIT
#include "capture.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "common/options.h"

namespace hdr_merge {
namespace {

using hdr::ErrorCode;
using hdr::make_error;

std::string file_name(const std::string& path) {
    return std::filesystem::path(path).filename().string();
}

std::string warp_text(const hdr::merge::Warp& w) {
    std::ostringstream s;
    s << std::setprecision(4) << "[" << w[0] << " " << w[1] << " " << w[2] << "; " << w[3] << " "
      << w[4] << " " << w[5] << "; " << w[6] << " " << w[7] << " " << w[8] << "]";
    return s.str();
}

}  // namespace

void add_capture_options(CLI::App& app, CaptureOptions* o) {
    app.add_flag("--align", o->align, "align frames (translation: Ward 2003 bitmaps)");
    app.add_option("--align-model",
                   o->align_model,
                   "align with this model: translation, similarity or homography (OpenCV ECC "
                   "on rank images); implies --align");
    app.add_flag("--no-align-check",
                 o->no_align_check,
                 "do not measure whether the frames are misaligned (by default a stack shifted "
                 "by 2 px or more is aligned by translation, with a note)");
    app.add_flag("--deghost",
                 o->deghost,
                 "ghost-free merge: frames that disagree with a reference frame through the "
                 "response and noise model get zero weight there (hdr/merge/deghost.h)");
    app.add_option("--reference",
                   o->reference,
                   "with --deghost: the reference frame, K as in the frame table (default: the "
                   "best exposed)")
        ->check(hdr::cli::at_least(1));
    app.add_option("--ghost-mask",
                   o->ghost_mask,
                   "with --deghost: write the rejected share of the other frames per pixel "
                   "(0: all agree, 1: the reference alone), format by extension");
}

hdr::Result<void> check_capture_flags(const CLI::App& app, const CaptureOptions& o) {
    if (!o.deghost) {
        HDR_RETURN_IF_ERROR(hdr::cli::refuse_given(
            app, {"--reference", "--ghost-mask"}, "without --deghost (no reference is used)"));
    }
    if (o.align || !o.align_model.empty()) {
        HDR_RETURN_IF_ERROR(hdr::cli::refuse_given(
            app, {"--no-align-check"}, "with --align or --align-model (alignment is asked for)"));
    }
    if (!o.align_model.empty()) {
        if (auto m = hdr::merge::parse_align_model(o.align_model); !m.ok()) {
            return m.error().with_context("--align-model");
        }
    }
    return {};
}

hdr::Result<void> check_reference(const CaptureOptions& o, size_t frames) {
    if (o.reference > static_cast<int>(frames)) {
        return make_error(ErrorCode::kInvalidArgument,
                          "--reference",
                          "frame " + std::to_string(o.reference) +
                              " does not exist (the stack has " + std::to_string(frames) +
                              " frames)");
    }
    return {};
}

void apply_capture(const CaptureOptions& o, hdr::merge::StackMergeParams* sp) {
    sp->align = o.align || !o.align_model.empty();
    if (!o.align_model.empty()) {
        sp->alignment.model = *hdr::merge::parse_align_model(o.align_model);
    }
    sp->detect_misalignment = !o.no_align_check;
    sp->deghost = o.deghost;
    sp->deghosting.reference = o.reference - 1;  // -1: best exposed
    if (o.reference > 0) {
        // The merged map then has the reference's geometry as well as its content.
        sp->alignment.reference = o.reference - 1;
    }
}

std::vector<std::string> capture_notes(const hdr::merge::StackMergeResult& r,
                                       const std::vector<std::string>& images) {
    std::vector<std::string> lines;
    if (r.misalignment_detected) {
        lines.push_back("the frames are MISALIGNED (largest measured shift " +
                        std::to_string(r.measured_shift_px) +
                        " px): aligned by translation; for rotation use --align-model "
                        "similarity or homography, to keep them as they are --no-align-check");
    } else if (!r.alignment && r.measured_shift_px > 0) {
        lines.push_back("measured misalignment up to " + std::to_string(r.measured_shift_px) +
                        " px, not enough to explain the frames' differences: not aligned "
                        "(--align to align anyway)");
    }
    if (r.alignment) {
        const hdr::merge::AlignReport& a = *r.alignment;
        for (size_t k = 0; k < images.size() && k < a.frames.size(); ++k) {
            const hdr::merge::FrameAlignment& f = a.frames[k];
            std::ostringstream line;
            line << "align: " << file_name(images[k]) << ": ";
            const bool ref = static_cast<int>(k) == a.reference;
            if (a.model == hdr::merge::AlignModel::kTranslation) {
                line << "shift " << f.shift << (ref ? " (reference)" : "");
            } else if (ref) {
                line << "reference";
            } else {
                line << to_string(a.model) << " " << warp_text(f.warp) << ", ECC correlation "
                     << std::setprecision(3) << f.correlation;
            }
            if (f.dropped) {
                line << ": DROPPED, not merged (" << f.note << ")";
            } else if (!f.trusted) {
                line << " (not measured: " << f.note << ")";
            } else if (!f.note.empty()) {
                line << " (" << f.note << ")";
            }
            lines.push_back(line.str());
        }
    }
    if (r.deghost) {
        const hdr::merge::DeghostReport& d = r.deghost->report;
        std::ostringstream line;
        line << "deghost: reference " << file_name(images[static_cast<size_t>(d.reference)])
             << " (frame " << d.reference + 1 << "), noise " << d.noise.to_string()
             << "; rejected (weight < 0.5):";
        const char* sep = " ";
        for (size_t i = 0; i < r.kept.size(); ++i) {
            const size_t k = static_cast<size_t>(r.kept[i]);
            if (static_cast<int>(k) == d.reference) {
                continue;
            }
            line << sep << file_name(images[k]) << " " << std::setprecision(3)
                 << 100.0 * d.rejected_fraction[k] << "%";
            sep = ", ";
        }
        if (!d.note.empty()) {
            line << " (" << d.note << ")";
        }
        lines.push_back(line.str());
    }
    return lines;
}

}  // namespace hdr_merge
