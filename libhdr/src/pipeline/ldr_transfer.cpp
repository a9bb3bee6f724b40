// SPDX-License-Identifier: MIT
#include "hdr/pipeline/ldr_transfer.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace hdr::pipeline {
namespace {

// Applies f to every colour channel value of `image` (not to a fourth, alpha, channel).
template <class F>
void transform_colour(Image* image, F f) {
    const int nc = image->channels();
    const int cc = std::min(nc, 3);
    const int w = image->width();
    tbb::parallel_for(tbb::blocked_range<int>(0, image->height()),
                      [&](const tbb::blocked_range<int>& rows) {
                          for (int y = rows.begin(); y < rows.end(); ++y) {
                              float* p = image->row(y);
                              for (int x = 0; x < w; ++x, p += nc) {
                                  for (int c = 0; c < cc; ++c) {
                                      p[c] = f(p[c]);
                                  }
                              }
                          }
                      });
}

}  // namespace

bool is_ldr_format(io::FileFormat format) {
    return format == io::FileFormat::kPng || format == io::FileFormat::kJpeg ||
           format == io::FileFormat::kTiff;
}

Result<Image> decode_ldr_values(Image image, const tonemap::DisplayParams& display) {
    HDR_RETURN_IF_ERROR(display.validate());
    if (display.transfer == tonemap::TransferFunction::kLinear) {
        return image;
    }
    // LDR values are code / 255 or code / 65535; on the 16-bit grid both are exact
    // (c / 255 = 257 c / 65535), so one table of 65536 exact decodes serves every file.
    std::vector<float> table(65536);
    for (size_t i = 0; i < table.size(); ++i) {
        table[i] = static_cast<float>(tonemap::decode_display(i / 65535.0, display));
    }
    transform_colour(&image, [&](float v) {
        const long i = std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f);
        return table[static_cast<size_t>(i)];
    });
    return image;
}

Result<void> write_image_encoded(const std::string& path,
                                 const Image& image,
                                 const io::WriteOptions& options,
                                 const tonemap::DisplayParams& display,
                                 io::WriteReport* report) {
    HDR_RETURN_IF_ERROR(display.validate());
    const Result<io::FileFormat> format = io::format_from_extension(path);
    if (!format.ok() || !is_ldr_format(*format) ||
        display.transfer == tonemap::TransferFunction::kLinear) {
        return io::write_image(path, image, options, report);
    }
    Image encoded = image;
    transform_colour(&encoded, [&](float v) {
        // Only [0, 1] is encoded (the transfer maps 0 to 0 and 1 to 1). Values outside, and
        // NaN, pass as they are, so that the writer clamps them and its WriteReport counts
        // and quotes them in the linear values the caller gave.
        return !(v > 0.0f && v < 1.0f) ? v
                                       : static_cast<float>(tonemap::encode_display(v, display));
    });
    return io::write_image(path, std::move(encoded), options, report);
}

}  // namespace hdr::pipeline
