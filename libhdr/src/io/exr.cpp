// SPDX-License-Identifier: MIT
// OpenEXR reading and writing through the OpenEXR 3.1 library. This is the only file in libhdr
// that includes OpenEXR; every Iex::BaseExc (and std::exception) it throws is caught here.
#include "hdr/io/exr.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <Iex.h>
#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hdr/core/version.h"
#include "hdr/io/atomic_file.h"

#include "io/file_checks_impl.h"
#include "io/value_scan_impl.h"

namespace hdr::io {
namespace {

/// Threads for OpenEXR's (de)compression of one file. The per-file count only says how many
/// of OpenEXR's global worker threads a file may keep busy (ImfThreading.h): the global pool
/// starts with none, and then every block is compressed in the calling thread whatever the
/// per-file count (our 12 MP PIZ write took as long in wall time as in CPU time). So the first
/// EXR call gives the pool one worker per hardware thread if it has none; a count the
/// application has set itself (Imf::setGlobalThreadCount, before or after) is left as it is.
/// The bytes of a file do not depend on the thread count (blocks are written in line order).
int thread_count() {
    const int n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    static std::once_flag once;
    std::call_once(once, [n] {
        if (Imf::globalThreadCount() == 0) {
            Imf::setGlobalThreadCount(n);
        }
    });
    return n;
}

/// Header attributes that the writer sets itself: metadata entries of these names are not
/// written as string attributes (they would clash or be ignored).
bool is_reserved_attribute(const std::string& name) {
    static const std::array<const char*, 12> kReserved = {"channels",
                                                          "compression",
                                                          "dataWindow",
                                                          "displayWindow",
                                                          "lineOrder",
                                                          "pixelAspectRatio",
                                                          "screenWindowCenter",
                                                          "screenWindowWidth",
                                                          "comments",
                                                          "chromaticities",
                                                          "type",
                                                          "tiles"};
    for (const char* r : kReserved) {
        if (name == r) {
            return true;
        }
    }
    return false;
}

/// Refuses headers whose size no real file could hold: a scanline or tile chunk costs at least
/// a few bytes on disk, and even a constant image does not compress beyond a few thousand to one.
Result<void> check_plausible_size(
    const std::string& path, int64_t width, int64_t height, int channels, uintmax_t file_size) {
    const uint64_t pixels = static_cast<uint64_t>(width) * static_cast<uint64_t>(height);
    const uint64_t bytes = pixels * static_cast<uint64_t>(channels) * sizeof(float);
    constexpr uint64_t kMaxPixels = uint64_t{1} << 28;   // 268 Mpx, as the RGBE reader
    constexpr uint64_t kMaxRatio = 4096;                 // decoded float bytes per file byte
    constexpr uint64_t kAlwaysOk = uint64_t{256} << 20;  // 256 MiB
    if (pixels > kMaxPixels || (bytes > kAlwaysOk && bytes / kMaxRatio > file_size)) {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "implausible image size " + std::to_string(width) + "x" +
                              std::to_string(height) + " for a file of " +
                              std::to_string(file_size) + " bytes");
    }
    return {};
}

/// The value size of OpenEXR 3.1's fixed-size attribute types (Imf*Attribute.cpp), or -1.
int fixed_attribute_size(const std::string& type) {
    static const std::array<std::pair<const char*, int>, 24> kSizes = {{
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1},
    }};
    for (const auto& [name, size] : kSizes) {
        if (type == name) {
            return size;
        }
    }
    return -1;
}

/// Walks the attribute list of every header in the file, as OpenEXR 3.1 will read it (file
/// layout: magic, version, then per part `name\0 type\0 int32 size, value`, a 0 byte ending each
/// header and an empty header ending a multi-part list), before OpenEXR does: OpenEXR allocates
/// string, vector, preview and unknown-type values on the word of the declared size (found by
/// tests/fuzz/exr_fuzz: a 659-byte file asking for 1.75 GB), and reads the fixed-size types and
/// channel lists by their own length whatever the declared size says. So every declared size
/// must fit in the rest of the file and agree with the value (a fixed type's own size, a
/// channel list's entries, a preview's 8 + 4·w·h bytes), as every writer makes it; else
/// kCorruptData naming the attribute. Everything else is left to OpenEXR's own checks.
Result<void> check_attribute_sizes(const std::string& path, uintmax_t file_size) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return make_error(ErrorCode::kIoError, path, "cannot open");
    }
    unsigned char head[8] = {};
    if (!in.read(reinterpret_cast<char*>(head), 8) || head[0] != 0x76 || head[1] != 0x2f ||
        head[2] != 0x31 || head[3] != 0x01) {
        return {};  // not EXR (or too short): OpenEXR says so
    }
    const bool multipart = (head[5] & 0x10) != 0;              // version flags bit 12
    const size_t max_name = (head[5] & 0x04) != 0 ? 255 : 31;  // bit 10: long names
    auto read_name = [&](std::string* out) {
        out->clear();
        for (char c; in.get(c);) {
            if (c == '\0') {
                return true;
            }
            if (out->size() >= max_name) {
                return false;
            }
            out->push_back(c);
        }
        return false;
    };
    auto read_u32 = [&](uint32_t* v) {
        unsigned char b[4] = {};
        if (!in.read(reinterpret_cast<char*>(b), 4)) {
            return false;
        }
        *v = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
        return true;
    };
    std::string name;
    std::string type;
    for (int part = 0;; ++part) {
        for (bool first = true;; first = false) {
            if (!read_name(&name)) {
                return {};  // truncated or a name too long: OpenEXR reports it
            }
            if (name.empty()) {
                if (first && (part > 0 || !multipart)) {
                    return {};  // an empty header: the end of the part list
                }
                break;  // the end of this header
            }
            uint32_t raw = 0;
            if (!read_name(&type) || !read_u32(&raw)) {
                return {};
            }
            const int64_t size = static_cast<int32_t>(raw);
            const auto start = static_cast<int64_t>(in.tellg());
            auto bad = [&](const std::string& why) {
                return make_error(ErrorCode::kCorruptData,
                                  path,
                                  "header attribute '" + name + "' (" + type + ") " + why);
            };
            if (size < 0 || start < 0 || size > static_cast<int64_t>(file_size) - start) {
                return bad("claims " + std::to_string(size) + " bytes; the file has " +
                           std::to_string(file_size) + " in all");
            }
            const int fixed = fixed_attribute_size(type);
            if (fixed >= 0 && size != fixed) {
                return bad("has " + std::to_string(size) + " bytes; the type has " +
                           std::to_string(fixed));
            }
            if (type == "chlist") {
                // Entries `name\0` + 16 bytes, ended by an empty name.
                std::string channel;
                while (read_name(&channel) && !channel.empty()) {
                    in.seekg(16, std::ios::cur);
                }
                if (!in || static_cast<int64_t>(in.tellg()) - start != size) {
                    return bad("does not hold the " + std::to_string(size) + " bytes it claims");
                }
                continue;
            }
            if (type == "preview") {
                uint32_t w = 0;
                uint32_t h = 0;
                if (!read_u32(&w) || !read_u32(&h) ||
                    8 + 4 * uint64_t(w) * uint64_t(h) != static_cast<uint64_t>(size)) {
                    return bad("is not the 8 + 4 x width x height bytes it claims");
                }
                in.seekg(start + size);
                continue;
            }
            in.seekg(size, std::ios::cur);
        }
        if (!multipart) {
            return {};
        }
    }
}

void read_header_metadata(const Imf::Header& header, Metadata* meta) {
    if (Imf::hasChromaticities(header)) {
        const Imf::Chromaticities& c = Imf::chromaticities(header);
        std::ostringstream s;
        s.precision(9);
        s << c.red.x << " " << c.red.y << " " << c.green.x << " " << c.green.y << " " << c.blue.x
          << " " << c.blue.y << " " << c.white.x << " " << c.white.y;
        meta->set(kMetaPrimaries, s.str());
    }
    const float par = header.pixelAspectRatio();
    if (par > 0.0f && std::isfinite(par) && par != 1.0f) {
        // EXR stores pixel width / height; kMetaPixAspect is height / width (Radiance).
        std::ostringstream s;
        s.precision(9);
        s << 1.0 / par;
        meta->set(kMetaPixAspect, s.str());
    }
    for (auto it = header.begin(); it != header.end(); ++it) {
        const auto* str = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
        if (str == nullptr || std::string(it.name()) == "type") {
            continue;
        }
        if (std::string(it.name()) == "comments") {
            // One header line per comment line, as Radiance keeps history lines.
            std::istringstream lines(str->value());
            std::string line;
            while (std::getline(lines, line)) {
                if (!line.empty()) {
                    meta->add(kMetaHeaderLine, line);
                }
            }
        } else {
            meta->add(it.name(), str->value());
        }
    }
}

/// Which channels of the file we read, in the order of the output image.
struct ChannelPlan {
    std::vector<std::string> names;
    bool luminance_chroma = false;  ///< read through RgbaInputFile (RY/BY subsampled chroma)
};

Result<ChannelPlan> plan_channels(const std::string& path, const Imf::ChannelList& list) {
    auto has = [&](const char* n) { return list.findChannel(n) != nullptr; };
    ChannelPlan plan;
    if (has("RY") || has("BY")) {
        plan.luminance_chroma = true;
        plan.names = {"R", "G", "B"};
        if (has("A")) {
            plan.names.push_back("A");
        }
        return plan;
    }
    if (has("R") && has("G") && has("B")) {
        plan.names = {"R", "G", "B"};
        if (has("A")) {
            plan.names.push_back("A");
        }
    } else if (has("Y")) {
        plan.names = {"Y"};  // a Y (+A) file reads as one grey channel; alpha is dropped
    } else {
        std::string names;
        int count = 0;
        for (auto it = list.begin(); it != list.end(); ++it) {
            names += names.empty() ? "" : ", ";
            names += std::string(it.name());
            ++count;
        }
        if (count == 1) {
            plan.names = {list.begin().name()};  // a lone channel of any name reads as grey
        } else {
            return make_error(ErrorCode::kUnsupported,
                              path,
                              "no R,G,B or Y channels (channels: " +
                                  (names.empty() ? std::string("none") : names) + ")");
        }
    }
    for (const std::string& n : plan.names) {
        const Imf::Channel* ch = list.findChannel(n);
        if (ch->xSampling != 1 || ch->ySampling != 1) {
            return make_error(ErrorCode::kUnsupported, path, "subsampled channel '" + n + "'");
        }
    }
    return plan;
}

Result<Image> read_exr_impl(const std::string& path, uintmax_t file_size) {
    Imf::InputFile file(path.c_str(), thread_count());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const int64_t width = static_cast<int64_t>(dw.max.x) - dw.min.x + 1;
    const int64_t height = static_cast<int64_t>(dw.max.y) - dw.min.y + 1;
    if (width <= 0 || height <= 0 || width > INT32_MAX || height > INT32_MAX) {
        return make_error(ErrorCode::kCorruptData, path, "empty or inverted data window");
    }
    HDR_ASSIGN_OR_RETURN(const ChannelPlan plan, plan_channels(path, header.channels()));
    const int channels = static_cast<int>(plan.names.size());
    HDR_RETURN_IF_ERROR(check_plausible_size(path, width, height, channels, file_size));

    Image image(static_cast<int>(width), static_cast<int>(height), channels);
    if (plan.luminance_chroma) {
        // RgbaInputFile reconstructs RGB from luminance and subsampled chroma.
        Imf::RgbaInputFile rgba(path.c_str(), thread_count());
        std::vector<Imf::Rgba> buf(static_cast<size_t>(width) * static_cast<size_t>(height));
        rgba.setFrameBuffer(buf.data() - dw.min.x - dw.min.y * width, 1, width);
        rgba.readPixels(dw.min.y, dw.max.y);
        float* out = image.data().data();
        for (size_t i = 0; i < buf.size(); ++i) {
            out[i * channels + 0] = buf[i].r;
            out[i * channels + 1] = buf[i].g;
            out[i * channels + 2] = buf[i].b;
            if (channels == 4) {
                out[i * channels + 3] = buf[i].a;
            }
        }
    } else {
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(float) * channels;
        const size_t ys = xs * static_cast<size_t>(width);
        for (int c = 0; c < channels; ++c) {
            // OpenEXR converts half and uint channels to the FLOAT slice type for us.
            fb.insert(plan.names[c],
                      Imf::Slice::Make(Imf::FLOAT, image.data().data() + c, dw, xs, ys));
        }
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
    }
    read_header_metadata(header, &image.metadata());
    return image;
}

Imf::Compression to_imf(ExrCompression c) {
    switch (c) {
        case ExrCompression::kNone:
            return Imf::NO_COMPRESSION;
        case ExrCompression::kRle:
            return Imf::RLE_COMPRESSION;
        case ExrCompression::kZips:
            return Imf::ZIPS_COMPRESSION;
        case ExrCompression::kZip:
            return Imf::ZIP_COMPRESSION;
        case ExrCompression::kPiz:
            return Imf::PIZ_COMPRESSION;
        case ExrCompression::kPxr24:
            return Imf::PXR24_COMPRESSION;
        case ExrCompression::kB44:
            return Imf::B44_COMPRESSION;
        case ExrCompression::kB44a:
            return Imf::B44A_COMPRESSION;
        case ExrCompression::kDwaa:
            return Imf::DWAA_COMPRESSION;
        case ExrCompression::kDwab:
            return Imf::DWAB_COMPRESSION;
    }
    return Imf::ZIP_COMPRESSION;
}

Result<void> write_header_metadata(const std::string& path,
                                   const Metadata& meta,
                                   Imf::Header* header) {
    std::string comments;
    bool have_software = false;
    for (const auto& [key, value] : meta.entries()) {
        if (key == kMetaPrimaries) {
            std::istringstream s(value);
            std::array<float, 8> v{};
            for (float& f : v) {
                s >> f;
            }
            std::string rest;
            if (s.fail() || (s >> rest)) {
                return make_error(ErrorCode::kInvalidData,
                                  path,
                                  "metadata 'primaries' is not 8 numbers: '" + value + "'");
            }
            Imf::addChromaticities(*header,
                                   Imf::Chromaticities(Imath::V2f(v[0], v[1]),
                                                       Imath::V2f(v[2], v[3]),
                                                       Imath::V2f(v[4], v[5]),
                                                       Imath::V2f(v[6], v[7])));
        } else if (key == kMetaPixAspect) {
            const std::optional<double> pa = meta.get_double(kMetaPixAspect);
            if (!pa || !(*pa > 0.0) || !std::isfinite(*pa)) {
                return make_error(ErrorCode::kInvalidData,
                                  path,
                                  "metadata 'pixaspect' is not a positive number: '" + value + "'");
            }
            header->pixelAspectRatio() = static_cast<float>(1.0 / *pa);
        } else if (key == kMetaHeaderLine) {
            comments += comments.empty() ? "" : "\n";
            comments += value;
        } else if (!is_reserved_attribute(key) && header->find(key) == header->end()) {
            header->insert(key, Imf::StringAttribute(value));
            have_software = have_software || key == kMetaSoftware;
        }
    }
    if (!comments.empty()) {
        Imf::addComments(*header, comments);
    }
    if (!have_software) {
        header->insert(std::string(kMetaSoftware),
                       Imf::StringAttribute(std::string("libhdr ") + hdr::version_string()));
    }
    return {};
}

Result<void> write_exr_impl(const std::string& path,
                            const std::string& tmp,
                            const Image& image,
                            const WriteOptions& options,
                            bool half) {
    static const std::array<const char*, 4> kRgba = {"R", "G", "B", "A"};
    const int channels = image.channels();
    Imf::Header header(image.width(), image.height());
    header.compression() = to_imf(options.exr_compression);
    HDR_RETURN_IF_ERROR(write_header_metadata(path, image.metadata(), &header));

    const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
    std::vector<const char*> names;
    if (channels == 1) {
        names = {"Y"};
    } else {
        names.assign(kRgba.begin(), kRgba.begin() + channels);
    }
    for (const char* n : names) {
        header.channels().insert(n, Imf::Channel(type));
    }
    Imf::OutputFile out(tmp.c_str(), header, thread_count());
    if (!half) {
        const size_t xs = sizeof(float) * channels;
        const size_t ys = xs * image.width();
        // OpenEXR only reads output slices; the const_cast is its API's, not a write.
        char* base = reinterpret_cast<char*>(const_cast<float*>(image.data().data()));
        Imf::FrameBuffer fb;
        for (int c = 0; c < channels; ++c) {
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        }
        out.setFrameBuffer(fb);
        out.writePixels(image.height());
        return {};
    }
    // OpenEXR's OutputFile does not convert pixel types, so half output goes through a half
    // buffer. Imath::half rounds to nearest even, so finite magnitudes >= 65520 would become
    // infinity: they are clamped to half's largest, 65504, first (NaN and infinities pass
    // unchanged). The buffer holds one band of kHalfBandRows rows, reused band after band
    // (issue #17: a whole-image half buffer was 73 MB of fresh pages for a 12 MP merge, whose
    // zeroing by the kernel was a measurable share of the write, docs/measurements.md "#17
    // (session 6) whole merge"). The band is a whole number of every scan-line compression's
    // blocks (1, 16, 32 or 256 rows), so each writePixels call hands OpenEXR whole blocks to
    // compress on its threads; a file's bytes do not depend on how its lines are handed over
    // (blocks are compressed from their own lines and written in line order). The conversion
    // runs over rows on oneTBB's threads, each value on its own: the same halves for any
    // thread count.
    constexpr int kHalfBandRows = 256;
    const int band_rows = std::min(kHalfBandRows, image.height());
    const size_t row = static_cast<size_t>(image.width()) * channels;
    const size_t xs = sizeof(Imath::half) * channels;
    const size_t ys = xs * image.width();
    std::vector<Imath::half> band(row * static_cast<size_t>(band_rows));
    const std::span<const float> src = image.data();
    for (int y0 = 0; y0 < image.height(); y0 += band_rows) {
        const int rows = std::min(band_rows, image.height() - y0);
        tbb::parallel_for(
            tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& r) {
                const float* in = src.data() + static_cast<size_t>(y0) * row;
                for (size_t i = r.begin() * row; i < r.end() * row; ++i) {
                    const float v = in[i];
                    const bool overflow = std::fabs(v) >= detail::kHalfOverflow && std::isfinite(v);
                    band[i] = Imath::half(overflow ? std::copysign(detail::kHalfMax, v) : v);
                }
            });
        // The slices' base is where pixel (0, 0) would be for this band's rows (OpenEXR
        // addresses pixel (x, y) at base + x * xStride + y * yStride).
        char* base = reinterpret_cast<char*>(band.data()) - static_cast<ptrdiff_t>(y0) * ys;
        Imf::FrameBuffer fb;
        for (int c = 0; c < channels; ++c) {
            fb.insert(names[c], Imf::Slice(Imf::HALF, base + c * sizeof(Imath::half), xs, ys));
        }
        out.setFrameBuffer(fb);
        out.writePixels(rows);
    }
    return {};
}

}  // namespace

Result<Image> read_exr(const std::string& path) {
    HDR_RETURN_IF_ERROR(detail::check_openable(path));
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) {
        return make_error(ErrorCode::kIoError, path, "cannot determine file size");
    }
    if (size == 0) {
        return make_error(ErrorCode::kCorruptData, path, "empty file");
    }
    HDR_RETURN_IF_ERROR(check_attribute_sizes(path, size));
    try {
        return read_exr_impl(path, size);
    } catch (const Iex::ErrnoExc& e) {
        return make_error(ErrorCode::kIoError, path, std::string("OpenEXR: ") + e.what());
    } catch (const Iex::BaseExc& e) {
        // OpenEXR's messages often name the file too; ours comes first so callers can rely on it.
        return make_error(ErrorCode::kCorruptData, path, std::string("OpenEXR: ") + e.what());
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kCorruptData, path, "out of memory decoding the image");
    } catch (const std::exception& e) {
        return make_error(ErrorCode::kInternal, path, std::string("OpenEXR: ") + e.what());
    }
}

Result<void> write_exr(const std::string& path,
                       const Image& image,
                       const WriteOptions& options,
                       WriteReport* report) {
    const auto compression = static_cast<int>(options.exr_compression);
    if (compression < static_cast<int>(ExrCompression::kNone) ||
        compression > static_cast<int>(ExrCompression::kDwab)) {
        return make_error(ErrorCode::kInvalidArgument, path, "invalid EXR compression value");
    }
    if (image.empty()) {
        return make_error(ErrorCode::kInvalidArgument, path, "cannot write an empty image");
    }
    if (image.channels() != 1 && image.channels() != 3 && image.channels() != 4) {
        return make_error(ErrorCode::kUnsupported,
                          path,
                          "EXR writer takes 1 (Y), 3 (RGB) or 4 (RGBA) channels, image has " +
                              std::to_string(image.channels()));
    }
    // What half would lose: finite values that would round to infinity, nonzero ones that
    // would round to zero. Scanned when the choice is ours or a report is wanted.
    detail::ValueScan scan;
    if (report != nullptr || !options.half.has_value()) {
        scan = detail::scan_values(image, detail::kHalfOverflow, detail::kHalfUnderflow);
    }
    const size_t overflow = scan.above + scan.below_neg;
    const bool half = options.half.value_or(overflow == 0 && scan.tiny == 0);
    Result<void> written = write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        try {
            return write_exr_impl(path, tmp, image, options, half);
        } catch (const Iex::BaseExc& e) {
            return make_error(ErrorCode::kIoError, path, std::string("OpenEXR: ") + e.what());
        } catch (const std::exception& e) {
            return make_error(ErrorCode::kInternal, path, std::string("OpenEXR: ") + e.what());
        }
    });
    if (!written.ok() || report == nullptr) {
        return written;
    }
    *report = WriteReport{};
    report->format = FileFormat::kExr;
    report->exr_half = half;
    report->max_finite = scan.max_finite;
    report->nonfinite = scan.nonfinite();
    std::vector<std::string>& notes = report->notes;
    if (!options.half.has_value() && !half) {
        if (overflow > 0) {
            notes.push_back("values up to " + detail::format_number(scan.max_finite) +
                            " exceed half's largest finite value, 65504: written as 32-bit "
                            "float");
        } else {
            notes.push_back(std::to_string(scan.tiny) +
                            " nonzero values at or below 2^-25 (3e-08) would round to 0 in "
                            "half: written as 32-bit float");
        }
    }
    if (half) {
        report->clamped = overflow;
        report->flushed = scan.tiny;
        if (overflow > 0) {
            notes.push_back(std::to_string(overflow) + " values beyond half's range (up to " +
                            detail::format_number(scan.max_finite) + ") clamped to ±65504");
        }
        if (scan.tiny > 0) {
            notes.push_back(std::to_string(scan.tiny) +
                            " nonzero values at or below 2^-25 (3e-08) flushed to 0 in half");
        }
    }
    if (report->nonfinite > 0) {
        notes.push_back(std::to_string(report->nonfinite) +
                        " NaN or infinite values in the image, stored as they are");
    }
    return written;
}

}  // namespace hdr::io
