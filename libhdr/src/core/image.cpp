// SPDX-License-Identifier: MIT
#include "hdr/core/image.h"

#include <cstdint>
#include <sstream>

#include "core/huge_pages_impl.h"

namespace hdr {

Image::Image(int width, int height, int channels, float fill)
    : width_(width), height_(height), channels_(channels) {
    HDR_CHECK(width >= 0 && height >= 0 && channels >= 1)
        << "bad image shape " << width << "x" << height << "x" << channels;
    const size_t n = static_cast<size_t>(width) * height * channels;
    data_.reserve(n);
    advise_huge_pages(data_.data(), n * sizeof(float));
    // Large images: the kernel zero-fills their fresh pages on all cores, not in this thread.
    detail::populate_pages_in_parallel(data_.data(), n * sizeof(float));
    data_.assign(n, fill);
}

void Image::advise_huge_pages(void* data, size_t bytes) {
    // Large images: transparent huge pages before the first touch (see core/huge_pages_impl.h).
    detail::advise_huge_pages(data, bytes);
}

Image Image::from_view(ImageView<const float> v) {
    Image out(v.width, v.height, v.channels);
    for (int y = 0; y < v.height; ++y) {
        float* dst = out.row(y);
        for (int x = 0; x < v.width; ++x) {
            for (int c = 0; c < v.channels; ++c) {
                *dst++ = v(x, y, c);
            }
        }
    }
    return out;
}

std::string Image::to_string() const {
    std::ostringstream os;
    os << "Image(" << width_ << "x" << height_ << "x" << channels_ << ")";
    return os.str();
}

}  // namespace hdr
