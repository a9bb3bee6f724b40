// SPDX-License-Identifier: MIT
#include "hdr/pipeline/raw_stack.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <utility>

#include "hdr/io/exif.h"

#include "stack_checks_impl.h"

namespace hdr::pipeline {

Result<bool> is_raw_stack(std::span<const std::string> images) {
    if (images.empty()) {
        return false;
    }
    const bool first = io::is_raw_extension(images[0]);
    for (const std::string& p : images) {
        if (io::is_raw_extension(p) != first) {
            return make_error(ErrorCode::kInvalidArgument,
                              p,
                              first ? "not a raw file, in a stack of raw files (" + images[0] +
                                          "): raw and other frames cannot be merged together"
                                    : "a raw file, in a stack of non-raw files (" + images[0] +
                                          "): raw and other frames cannot be merged together");
        }
    }
    return first;
}

Result<StackFrames> frames_from_raw(std::span<const std::string> images) {
    if (images.empty()) {
        return make_error(ErrorCode::kInvalidArgument, "", "no images");
    }
    StackFrames f;
    f.images = std::vector<std::string>(images.begin(), images.end());
    for (const std::string& p : images) {
        HDR_ASSIGN_OR_RETURN(const io::RawInfo info, io::read_raw_info(p));
        f.infos.push_back(info.exposure);
    }
    HDR_ASSIGN_OR_RETURN(f.exposures, io::relative_exposures(f.images, f.infos, &f.notes));
    return f;
}

Result<RawStackResult> merge_raw_stack(std::span<const std::string> images,
                                       std::span<const double> exposures,
                                       const RawStackParams& params,
                                       const StageProgressFn& progress) {
    HDR_RETURN_IF_ERROR(detail::check_stack_files(images, exposures));
    HDR_RETURN_IF_ERROR(params.read.validate());
    HDR_RETURN_IF_ERROR(params.merge.validate());
    for (size_t k = 0; k < images.size(); ++k) {
        if (!std::isfinite(exposures[k]) || exposures[k] <= 0) {
            return make_error(
                ErrorCode::kInvalidData, images[k], "exposure value must be finite and > 0");
        }
    }
    // LibRaw demosaics with OpenMP inside each frame, so the frames are read one after another.
    std::vector<io::RawImage> raws;
    raws.reserve(images.size());
    for (size_t k = 0; k < images.size(); ++k) {
        if (progress) {
            progress("reading", static_cast<double>(k) / images.size());
        }
        HDR_ASSIGN_OR_RETURN(io::RawImage r, io::read_raw(images[k], params.read));
        const io::RawImage& first = raws.empty() ? r : raws.front();
        if (r.camera.width != first.camera.width || r.camera.height != first.camera.height) {
            return make_error(ErrorCode::kInvalidData,
                              images[k],
                              std::to_string(r.camera.width) + "x" +
                                  std::to_string(r.camera.height) + ", not " +
                                  std::to_string(first.camera.width) + "x" +
                                  std::to_string(first.camera.height) + " as " + images[0]);
        }
        if (r.info.make != first.info.make || r.info.model != first.info.model) {
            return make_error(ErrorCode::kInvalidData,
                              images[k],
                              "taken with " + r.info.make + " " + r.info.model + ", not " +
                                  first.info.make + " " + first.info.model + " as " + images[0] +
                                  ": one camera's frames only");
        }
        raws.push_back(std::move(r));
    }
    if (progress) {
        progress("reading", 1.0);
    }
    RawStackResult out;
    for (const io::RawImage& r : raws) {
        out.infos.push_back(r.info);
    }
    Result<std::array<double, 3>> wb =
        io::white_balance_multipliers(raws[0].info, params.white_balance);
    if (!wb.ok()) {
        return wb.error().with_context(images[0]);
    }
    out.white_balance = *wb;
    out.rgb_cam = raws[0].info.rgb_cam;
    if (params.white_balance.mode == io::WhiteBalanceMode::kAsShot) {
        for (size_t k = 1; k < raws.size(); ++k) {
            const auto& a = raws[k].info.as_shot;
            const auto& b = raws[0].info.as_shot;
            if (std::abs(a[0] / b[0] - 1) > 0.01 || std::abs(a[2] / b[2] - 1) > 0.01) {
                std::ostringstream n;
                n << std::setprecision(4) << images[k] << ": as-shot white balance " << a[0] << ","
                  << a[1] << "," << a[2] << " differs from " << images[0] << "'s " << b[0] << ","
                  << b[1] << "," << b[2] << ": the first frame's is used for the stack";
                out.notes.push_back(n.str());
            }
        }
    }

    std::vector<merge::LinearFrame> frames;
    for (size_t k = 0; k < raws.size(); ++k) {
        merge::LinearFrame f;
        f.values = &raws[k].camera;
        f.clipped = raws[k].clipped;
        f.exposure = exposures[k];
        f.gain = raws[k].info.exposure.iso ? *raws[k].info.exposure.iso / 100.0 : 1.0;
        frames.push_back(f);
    }
    ProgressFn merge_progress;
    if (progress) {
        merge_progress = [&](double f) { progress("merging", f); };
    }
    HDR_ASSIGN_OR_RETURN(merge::LinearMergeResult merged,
                         merge::merge_linear(frames, params.merge, merge_progress));
    out.report = merged.report;
    out.radiance = io::camera_to_rec709(merged.radiance, out.white_balance, out.rgb_cam);
    out.camera_radiance = std::move(merged.radiance);
    return out;
}

}  // namespace hdr::pipeline
