// SPDX-License-Identifier: MIT
// PNG by rows (hdr/io/png_rows.h), the chunks written here and the image data compressed with
// zlib in independent segments on the thread pool, as pigz does for gzip (Adler, pigz.c).
// Written by hand because libpng deflates the image data as one serial stream and has no call
// that takes already-compressed IDAT data; the chunk layer is small (RFC 2083 §3-4) and
// libpng still decodes every file in the tests (PngRows.SegmentedFilesDecodeToTheRoundedValues):
// each segment of rows is a raw deflate stream started afresh and ended by a sync flush
// (deflate.c Z_SYNC_FLUSH: the blocks end byte-aligned and not final), the last one by
// Z_FINISH, so that their concatenation behind the two-byte zlib header is one valid deflate
// stream (RFC 1951 §3.2.3: a stream is any sequence of blocks of which the last is final;
// a fresh compressor never refers back past its own start). The zlib trailer's Adler-32 of the
// whole filtered data is the segments' checksums joined by adler32_combine (RFC 1950 §2.2).
// The split depends only on the image's width and PngRowsInfo::segment_rows, never on the
// thread count or on how the caller hands the rows in, so the bytes are always the same.
//
// Settings are OpenCV's PNG encoder's defaults (grfmt_png.cpp PngEncoder::write: SUB filter on
// every row, zlib level Z_BEST_SPEED, strategy Z_RLE, 16-bit samples big-endian). Z_RLE only
// ever matches the byte one back, so starting each segment without the previous one's window
// loses at most one match per segment; the sync flushes and the segments' own block headers
// cost a few hundred bytes per segment (docs/measurements.md #19, "speed").
#include "hdr/io/png_rows.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include <tbb/task_group.h>
#include <zlib.h>

#include "hdr/core/metadata.h"
#include "hdr/io/atomic_file.h"

namespace hdr::io {

namespace {

constexpr size_t kSegmentBytes = size_t{128} << 10;  // filtered bytes per segment, about
constexpr size_t kSegmentsInFlight = 4;              // compressed at once, then written

// One segment: its rows as given (floats in [0, 1] or codes), then its compressed bytes.
struct Segment {
    int rows = 0;
    bool last = false;
    std::vector<float> values;
    std::vector<uint16_t> codes;
    std::vector<uint8_t> filtered;
    std::vector<uint8_t> out;  // the compressed bytes are the first out_len
    size_t out_len = 0;
    uLong adler = 0;
    bool ok = true;
};

// ldr.cpp's quantisation: clamp to [0, 1] (NaN -> 0), then v * max + 0.5 truncated.
template <typename T>
inline T quantise(float v) {
    constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
    return static_cast<T>(std::min(1.0f, std::max(0.0f, v)) * kMax + 0.5f);
}

void put_be32(uint32_t v, uint8_t* p) {
    p[0] = static_cast<uint8_t>(v >> 24);
    p[1] = static_cast<uint8_t>(v >> 16);
    p[2] = static_cast<uint8_t>(v >> 8);
    p[3] = static_cast<uint8_t>(v);
}

}  // namespace

struct PngRowWriter::Impl {
    std::string path;
    std::FILE* file = nullptr;
    PngRowsInfo info;
    size_t row_values = 0;  // samples per row
    size_t row_bytes = 0;   // bytes per row, without the filter byte
    int bpp = 0;            // bytes per pixel (the SUB filter's distance)
    int segment_rows = 1;
    // Segments filled in turn, handed to the pool as each fills, and written in order once all
    // are (or the last row is) in; their buffers are kept from batch to batch, because fresh
    // buffers of this size come from mmap and cost a page fault per 4 KiB.
    std::vector<Segment> slots{kSegmentsInFlight};
    size_t filling = 0;  // the slot being filled; those before it are being compressed
    tbb::task_group tasks;
    uLong adler = 1;  // Adler-32 of the filtered bytes written so far
    bool header_written = false;
    bool io_failed = false;

    ~Impl() {
        tasks.wait();
        if (file != nullptr) {
            std::fclose(file);
        }
    }

    // One chunk whose data is `a` then `b` then `c` (any may be empty).
    void chunk(const char* type,
               std::span<const uint8_t> a,
               std::span<const uint8_t> b = {},
               std::span<const uint8_t> c = {}) {
        const size_t n = a.size() + b.size() + c.size();
        uint8_t head[8];
        put_be32(static_cast<uint32_t>(n), head);
        std::memcpy(head + 4, type, 4);
        uLong crc = crc32(0L, head + 4, 4);
        io_failed |= std::fwrite(head, 1, 8, file) != 8;
        for (std::span<const uint8_t> part : {a, b, c}) {
            if (!part.empty()) {  // (a null buffer would restart the CRC)
                crc = crc32_z(crc, part.data(), part.size());
                io_failed |= std::fwrite(part.data(), 1, part.size(), file) != part.size();
            }
        }
        uint8_t tail[4];
        put_be32(static_cast<uint32_t>(crc), tail);
        io_failed |= std::fwrite(tail, 1, 4, file) != 4;
    }

    // Filters and compresses one segment (a task: touches only `s`).
    void compress(Segment& s) const {
        const size_t line = row_bytes + 1;
        s.filtered.resize(static_cast<size_t>(s.rows) * line);
        // One row of bytes (big-endian samples), then SUB (PNG spec §9.2: each byte minus the
        // byte one pixel to its left) into the filtered line: separate loops without branches,
        // which the compiler vectorises.
        std::vector<uint8_t> raw(row_bytes);
        for (int r = 0; r < s.rows; ++r) {
            const size_t off = static_cast<size_t>(r) * row_values;
            if (info.bits == 8) {
                if (s.codes.empty()) {
                    const float* v = s.values.data() + off;
                    for (size_t i = 0; i < row_values; ++i) {
                        raw[i] = quantise<uint8_t>(v[i]);
                    }
                } else {
                    const uint16_t* c = s.codes.data() + off;
                    for (size_t i = 0; i < row_values; ++i) {
                        raw[i] = static_cast<uint8_t>(c[i]);
                    }
                }
            } else {
                for (size_t i = 0; i < row_values; ++i) {
                    const uint16_t v =
                        s.codes.empty() ? quantise<uint16_t>(s.values[off + i]) : s.codes[off + i];
                    raw[2 * i] = static_cast<uint8_t>(v >> 8);
                    raw[2 * i + 1] = static_cast<uint8_t>(v);
                }
            }
            uint8_t* dst = s.filtered.data() + static_cast<size_t>(r) * line;
            dst[0] = 1;
            const auto b = static_cast<size_t>(std::min<size_t>(bpp, row_bytes));
            std::memcpy(dst + 1, raw.data(), b);
            const uint8_t* cur = raw.data();
            uint8_t* f = dst + 1;
            for (size_t i = b; i < row_bytes; ++i) {
                f[i] = static_cast<uint8_t>(cur[i] - cur[i - b]);
            }
        }
        s.adler = adler32_z(1L, s.filtered.data(), s.filtered.size());
        z_stream z{};
        if (deflateInit2(&z, Z_BEST_SPEED, Z_DEFLATED, -15, 8, Z_RLE) != Z_OK) {
            s.ok = false;
            return;
        }
        // Sized once to the bound and kept (a resize down and up again would zero it anew); the
        // bound is for Z_FINISH, a sync flush adds an empty stored block (5 bytes) and up to 7
        // bits. Room left over (avail_out > 0) proves that deflate wrote everything.
        s.out.resize(std::max<size_t>(s.out.size(), deflateBound(&z, s.filtered.size()) + 16));
        z.next_in = s.filtered.data();
        z.avail_in = static_cast<uInt>(s.filtered.size());
        z.next_out = s.out.data();
        z.avail_out = static_cast<uInt>(s.out.size());
        const int rc = deflate(&z, s.last ? Z_FINISH : Z_SYNC_FLUSH);
        s.ok = (s.last ? rc == Z_STREAM_END : rc == Z_OK) && z.avail_in == 0 && z.avail_out > 0;
        s.out_len = s.out.size() - z.avail_out;
        deflateEnd(&z);
    }

    // Waits for the segments being compressed and writes them, in order, one IDAT each (the
    // first behind the zlib header, the last with the Adler-32 trailer). False on a zlib error.
    bool drain() {
        tasks.wait();
        bool ok = true;
        for (size_t i = 0; i < filling; ++i) {
            Segment* s = &slots[i];
            ok &= s->ok;
            if (!ok) {
                continue;
            }
            const size_t raw_len = static_cast<size_t>(s->rows) * (row_bytes + 1);
            adler = adler32_combine(adler, s->adler, static_cast<z_off_t>(raw_len));
            // CMF 0x78 (deflate, 32 KiB window), FLG 0x01 (fastest level, check bits).
            static const uint8_t kZlibHeader[2] = {0x78, 0x01};
            uint8_t trailer[4];
            put_be32(static_cast<uint32_t>(adler), trailer);
            chunk(
                "IDAT",
                header_written ? std::span<const uint8_t>() : std::span<const uint8_t>(kZlibHeader),
                std::span<const uint8_t>(s->out.data(), s->out_len),
                s->last ? std::span<const uint8_t>(trailer) : std::span<const uint8_t>());
            header_written = true;
            s->rows = 0;
            s->values.clear();
            s->codes.clear();
        }
        filling = 0;
        return ok;
    }

    // Hands the segment being filled to the pool (and drains when every slot is in flight).
    bool submit(bool last) {
        Segment* s = &slots[filling++];
        s->last = last;
        tasks.run([this, s] { compress(*s); });
        return filling < slots.size() && !last ? true : drain();
    }
};

PngRowWriter::PngRowWriter(std::unique_ptr<Impl> impl, const PngRowsInfo& info)
    : impl_(std::move(impl)), info_(info) {}

PngRowWriter::~PngRowWriter() = default;

Result<void> PngRowWriter::begin(const Metadata& metadata) {
    HDR_CHECK(!begun_) << "PngRowWriter::begin called twice";
    Impl& m = *impl_;
    static const uint8_t kSignature[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
    m.io_failed |= std::fwrite(kSignature, 1, 8, m.file) != 8;
    uint8_t ihdr[13];
    put_be32(static_cast<uint32_t>(info_.width), ihdr);
    put_be32(static_cast<uint32_t>(info_.height), ihdr + 4);
    ihdr[8] = static_cast<uint8_t>(info_.bits);
    ihdr[9] = info_.channels == 1 ? 0 : info_.channels == 3 ? 2 : 6;  // grey, RGB, RGBA
    ihdr[10] = 0;                                                     // deflate
    ihdr[11] = 0;                                                     // adaptive filtering
    ihdr[12] = 0;                                                     // not interlaced
    m.chunk("IHDR", ihdr);
    // As ldr.cpp did for OpenCV's files: four H.273 code points "p t m f" right after IHDR
    // (PNG 3rd edition cICP), else no chunk.
    if (const std::string* s = metadata.find(kMetaCicp)) {
        unsigned v[4] = {0, 0, 0, 0};
        if (std::sscanf(s->c_str(), "%u %u %u %u", &v[0], &v[1], &v[2], &v[3]) == 4 &&
            v[0] <= 255 && v[1] <= 255 && v[2] <= 255 && v[3] <= 1) {
            const uint8_t cicp[4] = {static_cast<uint8_t>(v[0]),
                                     static_cast<uint8_t>(v[1]),
                                     static_cast<uint8_t>(v[2]),
                                     static_cast<uint8_t>(v[3])};
            m.chunk("cICP", cicp);
        }
    }
    if (m.io_failed) {
        return make_error(ErrorCode::kIoError, m.path, "write failed (disk full?)");
    }
    begun_ = true;
    return {};
}

template <typename T>
Result<void> PngRowWriter::write_any(std::span<const T> rows) {
    Impl& m = *impl_;
    const size_t rv = m.row_values;
    HDR_CHECK(begun_ && rows.size() % rv == 0 &&
              rows_ + static_cast<int64_t>(rows.size() / rv) <= info_.height)
        << "PngRowWriter::write_rows: " << rows.size() << " values after " << rows_ << " rows";
    const int n = static_cast<int>(rows.size() / rv);
    for (int k = 0; k < n;) {
        Segment& seg = m.slots[m.filling];
        const int take = std::min(n - k, m.segment_rows - seg.rows);
        auto& dst = [&]() -> std::vector<T>& {
            if constexpr (std::is_same_v<T, float>) {
                return seg.values;
            } else {
                return seg.codes;
            }
        }();
        if (dst.empty()) {
            dst.reserve(static_cast<size_t>(m.segment_rows) * rv);
        }
        dst.insert(dst.end(),
                   rows.begin() + static_cast<std::ptrdiff_t>(k * rv),
                   rows.begin() + static_cast<std::ptrdiff_t>((k + take) * rv));
        seg.rows += take;
        k += take;
        rows_ += take;
        if (seg.rows == m.segment_rows || rows_ == info_.height) {
            if (!m.submit(rows_ == info_.height)) {
                return make_error(ErrorCode::kInternal, m.path, "PNG: zlib could not compress");
            }
        }
    }
    if (m.io_failed) {
        return make_error(ErrorCode::kIoError, m.path, "write failed (disk full?)");
    }
    return {};
}

Result<void> PngRowWriter::write_rows(std::span<const float> rows) {
    return write_any(rows);
}

Result<void> PngRowWriter::write_code_rows(std::span<const uint16_t> rows) {
    return write_any(rows);
}

Result<void> PngRowWriter::finish() {
    Impl& m = *impl_;
    if (!begun_ || rows_ != info_.height) {
        return make_error(ErrorCode::kInternal,
                          m.path,
                          "PNG: " + std::to_string(rows_) + " of " + std::to_string(info_.height) +
                              " rows written");
    }
    m.chunk("IEND", {});
    std::FILE* f = m.file;
    m.file = nullptr;
    const bool flushed = !m.io_failed && std::fflush(f) == 0 && !std::ferror(f);
    if (std::fclose(f) != 0 || !flushed) {
        return make_error(ErrorCode::kIoError, m.path, "write failed (disk full?)");
    }
    return {};
}

Result<void> write_png_rows(const std::string& path,
                            const PngRowsInfo& info,
                            const std::function<Result<void>(PngRowWriter&)>& produce) {
    constexpr int kMaxDimension = std::numeric_limits<int32_t>::max();  // PNG spec §11.2.2
    if (info.width <= 0 || info.height <= 0 ||
        (info.channels != 1 && info.channels != 3 && info.channels != 4) ||
        (info.bits != 8 && info.bits != 16) || info.segment_rows < 0 ||
        static_cast<int64_t>(info.width) * info.channels * (info.bits / 8) >= kMaxDimension / 2) {
        return make_error(ErrorCode::kInvalidArgument,
                          path,
                          "PNG rows: bad size " + std::to_string(info.width) + "x" +
                              std::to_string(info.height) + ", " + std::to_string(info.channels) +
                              " channels, " + std::to_string(info.bits) + " bits");
    }
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        auto impl = std::make_unique<PngRowWriter::Impl>();
        impl->path = path;
        impl->info = info;
        impl->row_values = static_cast<size_t>(info.width) * info.channels;
        impl->bpp = info.channels * (info.bits / 8);
        impl->row_bytes = impl->row_values * (info.bits / 8);
        impl->segment_rows =
            info.segment_rows > 0
                ? info.segment_rows
                : static_cast<int>(std::max<size_t>(1, kSegmentBytes / (impl->row_bytes + 1)));
        impl->file = std::fopen(tmp.c_str(), "wb");
        if (impl->file == nullptr) {
            return make_error(ErrorCode::kIoError, path, "cannot create file");
        }
        PngRowWriter writer(std::move(impl), info);
        HDR_RETURN_IF_ERROR(produce(writer));
        return writer.finish();
    });
}

}  // namespace hdr::io
