// SPDX-License-Identifier: MIT
// The Radiance RGBE writer (hdr/io/rgbe.h): the header, per-pixel encoding (rgbe_impl.h) and
// new-style RLE, encoded in parallel blocks and written in order as they complete. The reader
// is rgbe_read.cpp.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <fcntl.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <unistd.h>

#include "hdr/core/metadata.h"
#include "hdr/core/version.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/rgbe.h"

#include "io/rgbe_impl.h"

namespace hdr::io {
namespace {

using rgbe_detail::kMaxRleWidth;
using rgbe_detail::kMinRleWidth;

// Radiance's MINRUN: shorter repeats are cheaper inside a literal.
constexpr int kMinRun = 4;

// Appends one channel plane of `len` bytes, RLE-coded: runs of >= kMinRun equal bytes as
// (128 + n, value), n <= 127; everything else in literal chunks (n <= 128, then n bytes).
uint8_t* rle_channel(const uint8_t* v, int len, uint8_t* out) {
    int lit = 0;
    int i = 0;
    auto flush = [&](int upto) {
        while (lit < upto) {
            const int n = std::min(128, upto - lit);
            *out++ = static_cast<uint8_t>(n);
            std::memcpy(out, v + lit, static_cast<size_t>(n));
            out += n;
            lit += n;
        }
    };
    while (i < len) {
        const int lim = std::min(len, i + 127);
        int j = i + 1;
        while (j < lim && v[j] == v[i]) {
            ++j;
        }
        if (j - i >= kMinRun) {
            flush(i);
            *out++ = static_cast<uint8_t>(128 + (j - i));
            *out++ = v[i];
            lit = j;
        }
        i = j;
    }
    flush(len);
    return out;
}

size_t max_row_bytes(int w) {
    const bool rle = w >= kMinRleWidth && w <= kMaxRleWidth;
    // RLE worst case per channel: all literals, one count byte per 128.
    return rle ? 4 + 4 * (static_cast<size_t>(w) + static_cast<size_t>(w) / 128 + 2)
               : 4 * static_cast<size_t>(w);
}

// Encodes row y (scaled by `gain`) at `out` (max_row_bytes(width) available); returns the end.
// `planes` is scratch of 4 * width bytes.
uint8_t* encode_row(const Image& im, int y, float gain, uint8_t* planes, uint8_t* out) {
    const int w = im.width();
    const float* src = im.row(y);
    const bool rle = w >= kMinRleWidth && w <= kMaxRleWidth;
    if (!rle) {
        for (int x = 0; x < w; ++x) {
            rgbe_detail::encode_pixel(
                src[3 * x] * gain, src[3 * x + 1] * gain, src[3 * x + 2] * gain, out + 4 * x);
        }
        return out + 4 * static_cast<size_t>(w);
    }
    uint8_t* r = planes;
    uint8_t* g = r + w;
    uint8_t* b = g + w;
    uint8_t* e = b + w;
    for (int x = 0; x < w; ++x) {
        uint8_t px[4];
        rgbe_detail::encode_pixel(
            src[3 * x] * gain, src[3 * x + 1] * gain, src[3 * x + 2] * gain, px);
        r[x] = px[0];
        g[x] = px[1];
        b[x] = px[2];
        e[x] = px[3];
    }
    *out++ = 2;
    *out++ = 2;
    *out++ = static_cast<uint8_t>(w >> 8);
    *out++ = static_cast<uint8_t>(w & 255);
    for (int c = 0; c < 4; ++c) {
        out = rle_channel(planes + static_cast<size_t>(c) * w, w, out);
    }
    return out;
}

// Encodes all rows in blocks, in parallel, handing each block to `sink` in row order as soon
// as it and its predecessors are done (a TBB pipeline), so writing overlaps encoding and the
// memory in flight is a few blocks. `sink(data, size)` returns false to stop.
template <typename Sink>
bool encode_pixels(const Image& im, float gain, Sink&& sink) {
    const int w = im.width();
    const int h = im.height();
    const int rows_per_block = std::max(1, std::min(h, (1 << 16) / w));
    const int blocks = (h + rows_per_block - 1) / rows_per_block;
    int next = 0;
    std::atomic<bool> ok{true};  // read by the input filter, written by the output filter
    using Block = std::vector<uint8_t>;
    tbb::parallel_pipeline(
        static_cast<size_t>(2 * tbb::info::default_concurrency() + 2),
        tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                        if (next >= blocks || !ok) {
                                            fc.stop();
                                            return 0;
                                        }
                                        return next++;
                                    }) &
            tbb::make_filter<int, std::shared_ptr<Block>>(
                tbb::filter_mode::parallel,
                [&](int blk) {
                    const int y0 = blk * rows_per_block;
                    const int y1 = std::min(h, y0 + rows_per_block);
                    auto out = std::make_shared<Block>(max_row_bytes(w) * (y1 - y0));
                    std::vector<uint8_t> planes(4 * static_cast<size_t>(w));
                    uint8_t* o = out->data();
                    for (int y = y0; y < y1; ++y) {
                        o = encode_row(im, y, gain, planes.data(), o);
                    }
                    out->resize(static_cast<size_t>(o - out->data()));
                    return out;
                }) &
            tbb::make_filter<std::shared_ptr<Block>, void>(
                tbb::filter_mode::serial_in_order, [&](const std::shared_ptr<Block>& blk) {
                    if (ok && !sink(blk->data(), blk->size())) {
                        ok = false;
                    }
                }));
    return ok;
}

struct Encoder {
    std::string header;
    float gain = 1.0f;
};

// The header text being built, one line at a time.
struct HeaderText {
    std::string text = "#?RADIANCE\n";

    // Appends `line` and its LF; a line that would break the header is refused: one holding an
    // LF, or ending in a CR (a reader takes CR LF for a line end). A CR inside a line is kept,
    // so that what the reader returns can be written back (found by tests/fuzz/rgbe_fuzz).
    Result<void> add(const std::string& line) {
        if (line.find('\n') != std::string::npos || (!line.empty() && line.back() == '\r')) {
            return make_error(ErrorCode::kInvalidData,
                              "",
                              "header line holds a line break: '" + line.substr(0, 80) + "'");
        }
        if (line.empty()) {
            return make_error(
                ErrorCode::kInvalidData, "", "empty header line (it would end the header)");
        }
        text += line;
        text += '\n';
        return {};
    }
};

Error bad_value(std::string_view key, const std::string& v) {
    return make_error(ErrorCode::kInvalidData,
                      "",
                      "metadata '" + std::string(key) + "' = '" + v.substr(0, 80) +
                          "' is not valid for a Radiance header");
}

// The kept header lines, then the software that wrote the source (when it was not us) and us.
Result<void> add_history(const Metadata& md, HeaderText* hdr) {
    for (const std::string& line : md.find_all(kMetaHeaderLine)) {
        HDR_RETURN_IF_ERROR(hdr->add(line));
    }
    const std::string ours = std::string("libhdr ") + version_string();
    if (const std::string* sw = md.find(kMetaSoftware); sw != nullptr && *sw != ours) {
        HDR_RETURN_IF_ERROR(hdr->add("SOFTWARE=" + *sw));
    }
    return hdr->add("SOFTWARE=" + ours);
}

// EXPOSURE, COLORCORR, PRIMARIES, PIXASPECT and VIEW from their metadata keys; returns the gain
// the pixels are multiplied by (the exposure). EXPOSURE, COLORCORR and PIXASPECT must lie in
// the range the reader accepts (plausible_header_product): we never write a file we refuse.
Result<float> add_variables(const Metadata& md, HeaderText* hdr) {
    // Exposure is written back and multiplied into the pixels, so a file read (EXPOSURE
    // divided out), written and read again gives the same pixels and the same exposure, and
    // Radiance tools see the same pixel values as in the original file.
    float gain = 1.0f;
    if (const std::string* ex = md.find(kMetaExposure)) {
        double v = 0;
        if (!rgbe_detail::parse_doubles(*ex, &v, 1) || !rgbe_detail::plausible_header_product(v)) {
            return bad_value(kMetaExposure, *ex);
        }
        gain = static_cast<float>(v);
        HDR_RETURN_IF_ERROR(hdr->add("EXPOSURE=" + rgbe_detail::format_double(v)));
    }
    if (const std::string* cc = md.find(kMetaColorCorr)) {
        double v[3];
        if (!rgbe_detail::parse_doubles(*cc, v, 3) ||
            !rgbe_detail::plausible_header_product(v[0]) ||
            !rgbe_detail::plausible_header_product(v[1]) ||
            !rgbe_detail::plausible_header_product(v[2])) {
            return bad_value(kMetaColorCorr, *cc);
        }
        HDR_RETURN_IF_ERROR(hdr->add("COLORCORR=" + rgbe_detail::format_double(v[0]) + " " +
                                     rgbe_detail::format_double(v[1]) + " " +
                                     rgbe_detail::format_double(v[2])));
    }
    if (const std::string* pr = md.find(kMetaPrimaries)) {
        double v[8];
        if (!rgbe_detail::parse_doubles(*pr, v, 8)) {
            return bad_value(kMetaPrimaries, *pr);
        }
        HDR_RETURN_IF_ERROR(hdr->add("PRIMARIES=" + rgbe_detail::primaries_text(v)));
    }
    if (const std::string* pa = md.find(kMetaPixAspect)) {
        double v = 0;
        if (!rgbe_detail::parse_doubles(*pa, &v, 1) || !rgbe_detail::plausible_header_product(v)) {
            return bad_value(kMetaPixAspect, *pa);
        }
        HDR_RETURN_IF_ERROR(hdr->add("PIXASPECT=" + rgbe_detail::format_double(v)));
    }
    if (const std::string* vw = md.find(kMetaView); vw != nullptr && !vw->empty()) {
        HDR_RETURN_IF_ERROR(hdr->add("VIEW=" + *vw));
    }
    return gain;
}

Result<Encoder> prepare(const Image& image) {
    if (image.channels() != 3) {
        return make_error(
            ErrorCode::kInvalidArgument,
            "",
            "RGBE needs a 3-channel image, got " + std::to_string(image.channels()) + " channels");
    }
    if (image.width() <= 0 || image.height() <= 0) {
        return make_error(ErrorCode::kInvalidArgument, "", "cannot write an empty image");
    }
    HeaderText hdr;
    HDR_RETURN_IF_ERROR(add_history(image.metadata(), &hdr));
    HDR_ASSIGN_OR_RETURN(const float gain, add_variables(image.metadata(), &hdr));
    hdr.text += "FORMAT=32-bit_rle_rgbe\n\n";
    hdr.text +=
        "-Y " + std::to_string(image.height()) + " +X " + std::to_string(image.width()) + "\n";
    return Encoder{std::move(hdr.text), gain};
}

}  // namespace

Result<std::string> encode_rgbe(const Image& image) {
    HDR_ASSIGN_OR_RETURN(const Encoder enc, prepare(image));
    std::string out;
    out.reserve(enc.header.size() + max_row_bytes(image.width()) * image.height());
    out += enc.header;
    encode_pixels(image, enc.gain, [&](const uint8_t* data, size_t size) {
        out.append(reinterpret_cast<const char*>(data), size);
        return true;
    });
    return out;
}

Result<void> write_rgbe(const std::string& path, const Image& image) {
    auto enc = prepare(image);
    if (!enc.ok()) {
        return enc.error().with_context(path);
    }
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd < 0) {
            return make_error(ErrorCode::kIoError,
                              path,
                              std::string("cannot create file: ") + std::strerror(errno));
        }
        int err = 0;
        auto put = [&](const uint8_t* data, size_t size) {
            while (size > 0) {
                const ssize_t n = ::write(fd, data, size);
                if (n < 0 && errno == EINTR) {
                    continue;
                }
                if (n <= 0) {
                    err = n < 0 ? errno : EIO;
                    return false;
                }
                data += n;
                size -= static_cast<size_t>(n);
            }
            return true;
        };
        bool ok = put(reinterpret_cast<const uint8_t*>(enc->header.data()), enc->header.size()) &&
                  encode_pixels(image, enc->gain, put);
        if (::close(fd) != 0 && ok) {
            ok = false;
            err = errno;
        }
        if (!ok) {
            return make_error(
                ErrorCode::kIoError, path, std::string("write failed: ") + std::strerror(err));
        }
        return {};
    });
}

}  // namespace hdr::io
