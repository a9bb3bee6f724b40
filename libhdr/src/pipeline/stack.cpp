// SPDX-License-Identifier: MIT
#include "hdr/pipeline/stack.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <utility>
#include <vector>

#include "hdr/io/exif.h"
#include "hdr/io/stack_file.h"
#include "hdr/pipeline/response_csv.h"

#include "stack_checks_impl.h"

namespace hdr::pipeline {
namespace {

/// "1/250 s" for times whose inverse is (within 1%) a whole number, else "0.3 s", "13 s".
std::string time_text(double t) {
    std::ostringstream s;
    const double inv = 1.0 / t;
    if (t < 1.0 && std::abs(inv - std::round(inv)) <= 0.01 * inv) {
        s << "1/" << std::round(inv) << " s";
    } else {
        s << std::setprecision(4) << t << " s";
    }
    return s.str();
}

/// Fills the exposure values and notes of `f` from its infos. `assumptions`: note what is held
/// constant because no frame records it (pointless for sources that never record it).
Result<StackFrames> finish(StackFrames f, bool assumptions) {
    HDR_ASSIGN_OR_RETURN(
        f.exposures, io::relative_exposures(f.images, f.infos, assumptions ? &f.notes : nullptr));
    for (size_t k = 0; k < f.exposures.size(); ++k) {
        for (size_t j = 0; j < k; ++j) {
            const double a = f.exposures[j];
            const double b = f.exposures[k];
            if (std::abs(a - b) <= 1e-3 * std::max(a, b)) {
                std::ostringstream n;
                n << "frames " << j + 1 << " and " << k + 1 << " share an exposure value ("
                  << std::setprecision(6) << a << "): they are averaged";
                f.notes.push_back(n.str());
                break;
            }
        }
    }
    return f;
}

}  // namespace

std::string StackFrames::table() const {
    std::vector<std::string> names;
    size_t width = 4;
    for (const std::string& p : images) {
        names.push_back(std::filesystem::path(p).filename().string());
        width = std::max(width, names.back().size());
    }
    std::ostringstream s;
    s << std::left << "frame  " << std::setw(static_cast<int>(width)) << "file"
      << "  " << std::setw(11) << "time" << std::setw(8) << "f/N" << std::setw(7) << "ISO"
      << std::setw(11) << "exposure"
      << "stops\n";
    for (size_t k = 0; k < images.size(); ++k) {
        const io::ExposureInfo& in = infos[k];
        auto number = [](const std::optional<double>& v) {
            std::ostringstream n;
            if (v) {
                n << std::setprecision(4) << *v;
            } else {
                n << "-";
            }
            return n.str();
        };
        std::ostringstream e;
        std::ostringstream stops;
        if (k < exposures.size()) {
            e << std::setprecision(5) << exposures[k];
            stops << std::showpos << std::fixed << std::setprecision(2)
                  << std::log2(exposures[k] / exposures[0]);
        }
        s << std::left << std::setw(7) << k + 1 << std::setw(static_cast<int>(width)) << names[k]
          << "  " << std::setw(11) << (in.exposure_time ? time_text(*in.exposure_time) : "-")
          << std::setw(8) << number(in.f_number) << std::setw(7) << number(in.iso) << std::setw(11)
          << e.str() << stops.str() << "\n";
    }
    return s.str();
}

Result<StackFrames> frames_from_stack_file(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::vector<io::StackEntry> entries, io::read_stack_file(path));
    StackFrames f;
    for (const io::StackEntry& e : entries) {
        f.images.push_back(e.image);
    }
    f.infos = io::stack_exposure_infos(entries);
    // A plain 'IMAGE SECONDS' file records no aperture or ISO by design: nothing to note.
    const bool columns = entries[0].f_number || entries[0].iso;
    return finish(std::move(f), columns);
}

Result<StackFrames> frames_from_exif(std::span<const std::string> images) {
    StackFrames f;
    f.images.assign(images.begin(), images.end());
    for (const std::string& p : images) {
        HDR_ASSIGN_OR_RETURN(io::ExposureInfo info, io::read_exposure_info(p));
        f.infos.push_back(std::move(info));
    }
    if (f.images.empty()) {
        return make_error(ErrorCode::kInvalidArgument, "", "no images");
    }
    return finish(std::move(f), true);
}

Result<StackFrames> frames_from_times(std::span<const std::string> images,
                                      std::span<const double> seconds) {
    if (images.size() != seconds.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(seconds.size()) + " times for " +
                              std::to_string(images.size()) + " images");
    }
    if (images.empty()) {
        return make_error(ErrorCode::kInvalidArgument, "", "no images");
    }
    StackFrames f;
    f.images.assign(images.begin(), images.end());
    for (const double t : seconds) {
        io::ExposureInfo info;
        info.exposure_time = t;
        f.infos.push_back(info);
    }
    return finish(std::move(f), false);
}

Result<merge::StackMergeResult> merge_stack(std::span<const std::string> images,
                                            std::span<const double> exposures,
                                            const StackParams& params,
                                            const StageProgressFn& progress) {
    HDR_RETURN_IF_ERROR(detail::check_stack_files(images, exposures));
    if (!params.response_file.empty() && params.response != merge::ResponseSource::kGiven) {
        return make_error(ErrorCode::kInvalidArgument,
                          params.response_file,
                          "a response file needs response = kGiven");
    }
    // The same file twice is a slip (two times for one frame), not two exposures.
    for (size_t k = 0; k < images.size(); ++k) {
        std::error_code ec;
        const std::filesystem::path a = std::filesystem::weakly_canonical(images[k], ec);
        for (size_t j = 0; j < k; ++j) {
            if (a == std::filesystem::weakly_canonical(images[j], ec)) {
                return make_error(ErrorCode::kInvalidArgument,
                                  images[k],
                                  "given twice (frames " + std::to_string(j + 1) + " and " +
                                      std::to_string(k + 1) + ")");
            }
        }
    }
    HDR_RETURN_IF_ERROR(io::check_exposure_values(images, exposures));
    // JPEG frames as bytes (io::read_stack_frames: half the memory of 16-bit storage, issue
    // #17), read in place by merge_frames' CodeView form; alignment and deghosting work on
    // CodeImages, so for them the frames are widened here, one by one, rather than copied
    // inside the merge with the bytes still held.
    HDR_ASSIGN_OR_RETURN(std::vector<CodeFrame> frames, io::read_stack_frames(images));
    const int bits = frames[0].bits;
    merge::StackMergeParams with_curve = params;
    if (!params.response_file.empty()) {
        HDR_ASSIGN_OR_RETURN(with_curve.response_curve, read_response_csv(params.response_file));
        if (Result<void> fit = merge::check_response(with_curve.response_curve, bits); !fit.ok()) {
            return Error{ErrorCode::kInvalidData, fit.error().message}.with_context(
                params.response_file);
        }
    }
    if (params.align || params.deghost) {
        std::vector<CodeImage> wide;
        wide.reserve(frames.size());
        for (CodeFrame& f : frames) {
            wide.push_back(f.take_wide());
        }
        return merge::merge_frames(
            std::span<const CodeImage>(wide), exposures, with_curve, progress);
    }
    std::vector<CodeView> views;
    views.reserve(frames.size());
    for (const CodeFrame& f : frames) {
        views.push_back(f.view());
    }
    return merge::merge_frames(std::span<const CodeView>(views), exposures, with_curve, progress);
}

}  // namespace hdr::pipeline
