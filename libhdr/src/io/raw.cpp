// SPDX-License-Identifier: MIT
#include "hdr/io/raw.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <utility>

#include <libraw/libraw.h>

#include "hdr/io/image_io.h"

#include "io/file_checks_impl.h"
#include "io/sniff_impl.h"

namespace hdr::io {
namespace {

const char* const kRawExtensions[] = {
    ".dng", ".cr2", ".cr3", ".crw", ".nef", ".nrw", ".arw", ".srf", ".sr2", ".orf", ".rw2", ".raf",
    ".pef", ".srw", ".3fr", ".erf", ".kdc", ".dcr", ".mrw", ".x3f", ".iiq", ".rwl", ".mos"};

/// LibRaw reports data errors (an unexpected end of file, corrupt data near an offset) through
/// a callback, and prints them to stderr when there is none; libhdr never prints, so the
/// callback keeps the first one for the error message.
struct DataErrors {
    int count = 0;
    std::string first;
};

void on_data_error(void* data, const char* /*file*/, const int offset) {
    auto* e = static_cast<DataErrors*>(data);
    if (e->count++ == 0) {
        e->first = offset < 0 ? "unexpected end of file (truncated?)"
                              : "corrupt data near byte " + std::to_string(offset);
    }
}

void on_memory_error(void* data, const char* /*file*/, const char* where) {
    auto* e = static_cast<DataErrors*>(data);
    if (e->count++ == 0) {
        e->first = std::string("out of memory in ") + (where ? where : "LibRaw");
    }
}

/// A LibRaw return code as an Error naming `path` and the step.
Error libraw_error(const std::string& path, const char* step, int rc) {
    if (rc > 0) {  // errno from opening or reading the file
        return make_error(ErrorCode::kIoError, path, std::string(step) + ": " + strerror(rc));
    }
    switch (rc) {
        case LIBRAW_FILE_UNSUPPORTED:
            return make_error(ErrorCode::kUnsupported,
                              path,
                              "not a raw file LibRaw " LIBRAW_VERSION_STR " can decode");
        case LIBRAW_IO_ERROR:
            return make_error(ErrorCode::kCorruptData,
                              path,
                              std::string(step) + ": read error (truncated or corrupt file)");
        case LIBRAW_DATA_ERROR:
            return make_error(
                ErrorCode::kCorruptData, path, std::string(step) + ": corrupt raw data");
        case LIBRAW_UNSUFFICIENT_MEMORY:
        case LIBRAW_TOO_BIG:
            return make_error(ErrorCode::kUnsupported,
                              path,
                              std::string(step) + ": " + libraw_strerror(rc) +
                                  " (the file's dimensions exceed LibRaw's memory limit)");
        default:
            return make_error(
                ErrorCode::kCorruptData, path, std::string(step) + ": " + libraw_strerror(rc));
    }
}

/// LibRaw, with the one internal it keeps protected that tells a 45°-rotated Fuji SuperCCD
/// layout apart.
class LibRawSensor : public LibRaw {
public:
    LibRawSensor() : LibRaw(0) {}

    int fuji_width() const { return libraw_internal_data.internal_output_params.fuji_width; }
};

/// The LibRaw object (large: allocated, not on the stack) with our callbacks.
struct Decoder {
    std::unique_ptr<LibRawSensor> raw = std::make_unique<LibRawSensor>();
    DataErrors errors;

    Decoder() {
        raw->set_dataerror_handler(on_data_error, &errors);
        raw->set_memerror_handler(on_memory_error, &errors);
    }
};

Result<void> open(Decoder& d, const std::string& path) {
    HDR_RETURN_IF_ERROR(detail::check_openable(path));
    const int rc = d.raw->open_file(path.c_str());
    if (rc != LIBRAW_SUCCESS) {
        // Say what a file that is no raw file at all is (LibRaw reads a short text file to
        // its end and calls it an I/O error); a TIFF-like or unknown binary file keeps
        // LibRaw's reason (a truncated DNG is an I/O error too).
        std::string head(16, '\0');
        std::ifstream in(path, std::ios::binary);
        in.read(head.data(), static_cast<std::streamsize>(head.size()));
        head.resize(static_cast<size_t>(std::max<std::streamsize>(0, in.gcount())));
        const std::string what = detail::describe_content(head);
        const std::optional<FileFormat> f = detail::sniff_format(head);
        if (rc <= 0 &&
            ((f && *f != FileFormat::kTiff) || what.rfind("a text file", 0) == 0 || head.empty())) {
            return make_error(ErrorCode::kUnsupported,
                              path,
                              "not a raw file LibRaw " LIBRAW_VERSION_STR " can decode: " + what);
        }
        return libraw_error(path, "opening", rc);
    }
    if (d.errors.count > 0) {
        return make_error(ErrorCode::kCorruptData, path, d.errors.first);
    }
    return {};
}

std::array<double, 3> normalised(const float* mul) {
    if (!(mul[1] > 0) || !std::isfinite(mul[1])) {
        return {1, 1, 1};
    }
    return {mul[0] / mul[1], 1.0, mul[2] / mul[1]};
}

std::string cfa_name(LibRaw& raw) {
    const libraw_iparams_t& id = raw.imgdata.idata;
    if (id.filters == 0) {
        return "none";
    }
    if (id.filters == 9) {
        return "X-Trans";
    }
    std::string s;
    for (int row = 0; row < 2; ++row) {
        for (int col = 0; col < 2; ++col) {
            const int c = raw.COLOR(row, col);
            s += c >= 0 && c < 4 ? id.cdesc[c] : '?';
        }
    }
    return s;
}

/// What the file records, from an opened (and perhaps unpacked) decoder.
RawInfo info_of(LibRaw& raw) {
    const libraw_data_t& d = raw.imgdata;
    RawInfo info;
    info.make = d.idata.make;
    info.model = d.idata.model;
    const bool swap = (d.sizes.flip & 4) != 0;
    info.width = swap ? d.sizes.height : d.sizes.width;
    info.height = swap ? d.sizes.width : d.sizes.height;
    info.cfa = cfa_name(raw);
    for (int c = 0; c < 3; ++c) {
        info.black[static_cast<size_t>(c)] = d.color.black + d.color.cblack[c];
    }
    info.white = d.color.maximum;
    if (d.other.shutter > 0) {
        info.exposure.exposure_time = d.other.shutter;
    }
    if (d.other.aperture > 0) {
        info.exposure.f_number = d.other.aperture;
    }
    if (d.other.iso_speed > 0) {
        info.exposure.iso = d.other.iso_speed;
        info.exposure.iso_tag = "LibRaw iso_speed";
    }
    info.has_as_shot = d.color.cam_mul[0] > 0 && d.color.cam_mul[1] > 0 && d.color.cam_mul[2] > 0;
    if (info.has_as_shot) {
        info.as_shot = normalised(d.color.cam_mul);
    }
    info.daylight = normalised(d.color.pre_mul);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            info.rgb_cam[static_cast<size_t>(3 * i + j)] = d.color.rgb_cam[i][j];
        }
    }
    return info;
}

/// A binary map dilated by a (2r+1)² box, in place (separable: rows, then columns, each a
/// running count of set values in the window).
void dilate(std::vector<uint8_t>& m, int w, int h, int r) {
    if (r <= 0) {
        return;
    }
    std::vector<uint8_t> tmp(m.size());
    for (int y = 0; y < h; ++y) {
        const uint8_t* in = m.data() + static_cast<size_t>(y) * w;
        uint8_t* out = tmp.data() + static_cast<size_t>(y) * w;
        int count = 0;
        for (int x = 0; x < std::min(r, w); ++x) {
            count += in[x];
        }
        for (int x = 0; x < w; ++x) {
            if (x + r < w) {
                count += in[x + r];
            }
            if (x - r - 1 >= 0) {
                count -= in[x - r - 1];
            }
            out[x] = count > 0;
        }
    }
    std::vector<int> count(static_cast<size_t>(w), 0);
    for (int y = 0; y < std::min(r, h); ++y) {
        for (int x = 0; x < w; ++x) {
            count[static_cast<size_t>(x)] += tmp[static_cast<size_t>(y) * w + x];
        }
    }
    for (int y = 0; y < h; ++y) {
        if (y + r < h) {
            for (int x = 0; x < w; ++x) {
                count[static_cast<size_t>(x)] += tmp[static_cast<size_t>(y + r) * w + x];
            }
        }
        if (y - r - 1 >= 0) {
            for (int x = 0; x < w; ++x) {
                count[static_cast<size_t>(x)] -= tmp[static_cast<size_t>(y - r - 1) * w + x];
            }
        }
        for (int x = 0; x < w; ++x) {
            m[static_cast<size_t>(y) * w + x] = count[static_cast<size_t>(x)] > 0;
        }
    }
}

/// Per colour R, G, B: the clipped CFA sites of a Bayer or X-Trans raw, in the visible area's
/// coordinates (before the file's rotation), widened by `radius`. Empty when the raw has no
/// single-component CFA data (then the caller masks by value after demosaicing).
std::array<std::vector<uint8_t>, 3> cfa_clip_maps(LibRaw& raw,
                                                  const RawReadParams& params,
                                                  size_t* clipped) {
    const libraw_data_t& d = raw.imgdata;
    std::array<std::vector<uint8_t>, 3> maps;
    if (d.idata.filters == 0 || d.rawdata.raw_image == nullptr) {
        return maps;
    }
    const int w = d.sizes.width;
    const int h = d.sizes.height;
    for (auto& m : maps) {
        m.assign(static_cast<size_t>(w) * h, 0);
    }
    const unsigned* cb = d.color.cblack;
    const size_t pitch = d.sizes.raw_pitch / 2;
    *clipped = 0;
    for (int row = 0; row < h; ++row) {
        const uint16_t* src =
            d.rawdata.raw_image + (row + d.sizes.top_margin) * pitch + d.sizes.left_margin;
        for (int col = 0; col < w; ++col) {
            int c = raw.COLOR(row, col);
            c = c == 3 ? 1 : c;  // the second green of a 4-colour pattern
            if (c < 0 || c > 2) {
                continue;
            }
            double black = d.color.black + cb[c];
            if (cb[4] > 0 && cb[5] > 0) {
                black += cb[6 + (row % cb[4]) * cb[5] + col % cb[5]];
            }
            const double level = black + params.clip_fraction * (d.color.maximum - black);
            if (src[col] >= level) {
                maps[static_cast<size_t>(c)][static_cast<size_t>(row) * w + col] = 1;
                ++*clipped;
            }
        }
    }
    for (auto& m : maps) {
        dilate(m, w, h, params.clip_radius);
    }
    return maps;
}

}  // namespace

bool is_raw_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    return std::find(std::begin(kRawExtensions), std::end(kRawExtensions), ext) !=
           std::end(kRawExtensions);
}

namespace {
struct DemosaicName {
    const char* name;
    Demosaic method;
    int libraw_quality;
};

constexpr DemosaicName kDemosaics[] = {{"linear", Demosaic::kLinear, 0},
                                       {"vng", Demosaic::kVng, 1},
                                       {"ppg", Demosaic::kPpg, 2},
                                       {"ahd", Demosaic::kAhd, 3},
                                       {"dcb", Demosaic::kDcb, 4},
                                       {"dht", Demosaic::kDht, 11},
                                       {"aahd", Demosaic::kAahd, 12}};
}  // namespace

Result<Demosaic> parse_demosaic(const std::string& name) {
    std::string names;
    for (const DemosaicName& d : kDemosaics) {
        if (name == d.name) {
            return d.method;
        }
        names += names.empty() ? d.name : std::string(", ") + d.name;
    }
    return make_error(ErrorCode::kInvalidArgument,
                      "",
                      "unknown demosaicing method '" + name + "' (valid: " + names + ")");
}

const char* to_string(Demosaic m) {
    for (const DemosaicName& d : kDemosaics) {
        if (d.method == m) {
            return d.name;
        }
    }
    return "?";
}

Result<void> RawReadParams::validate() const {
    if (!(clip_fraction > 0 && clip_fraction <= 1)) {
        return make_error(ErrorCode::kInvalidArgument, "", "clip_fraction must be in (0, 1]");
    }
    if (clip_radius < 0) {
        return make_error(ErrorCode::kInvalidArgument, "", "clip_radius must be >= 0");
    }
    return {};
}

std::string RawInfo::to_string() const {
    std::ostringstream s;
    s << make << " " << model << ", " << width << "x" << height << ", CFA " << cfa << ", black "
      << black[0] << "/" << black[1] << "/" << black[2] << ", white " << white;
    if (exposure.exposure_time) {
        s << ", " << std::setprecision(4) << *exposure.exposure_time << " s";
    }
    if (exposure.f_number) {
        s << ", f/" << *exposure.f_number;
    }
    if (exposure.iso) {
        s << ", ISO " << *exposure.iso;
    }
    return s.str();
}

Result<RawInfo> read_raw_info(const std::string& path) {
    try {
        Decoder d;
        HDR_RETURN_IF_ERROR(open(d, path));
        return info_of(*d.raw);
    } catch (const std::exception& e) {
        return make_error(ErrorCode::kInternal, path, std::string("LibRaw: ") + e.what());
    } catch (...) {
        return make_error(ErrorCode::kInternal, path, "LibRaw failed");
    }
}

namespace {

Result<RawImage> read_raw_unguarded(const std::string& path, const RawReadParams& params) {
    Decoder d;
    HDR_RETURN_IF_ERROR(open(d, path));
    LibRawSensor& raw = *d.raw;
    libraw_data_t& data = raw.imgdata;
    if (int rc = raw.unpack(); rc != LIBRAW_SUCCESS) {
        return libraw_error(path, "unpacking", rc);
    }
    if (d.errors.count > 0) {
        return make_error(ErrorCode::kCorruptData, path, d.errors.first);
    }
    if (data.idata.is_foveon || data.sizes.pixel_aspect != 1.0 || raw.fuji_width() != 0) {
        return make_error(ErrorCode::kUnsupported,
                          path,
                          "sensor layout not supported (Foveon, Fuji SuperCCD or non-square "
                          "pixels)");
    }
    if (data.color.maximum <= 0) {
        return make_error(ErrorCode::kInvalidData, path, "the file records no white level");
    }
    RawImage out;
    out.info = info_of(raw);
    if (out.info.black[0] >= out.info.white || out.info.black[1] >= out.info.white ||
        out.info.black[2] >= out.info.white) {
        return make_error(ErrorCode::kInvalidData,
                          path,
                          "black level " + std::to_string(out.info.black[1]) +
                              " is not below the white level " + std::to_string(out.info.white));
    }
    const std::array<std::vector<uint8_t>, 3> clip =
        cfa_clip_maps(raw, params, &out.info.clipped_sites);
    const int vis_w = data.sizes.width;
    const int vis_h = data.sizes.height;
    const int flip = data.sizes.flip;

    // Linear camera RGB, 16 bits, no balance: see the header.
    libraw_output_params_t& o = data.params;
    o.use_camera_wb = 0;
    o.use_auto_wb = 0;
    for (float& m : o.user_mul) {
        m = 1.0f;
    }
    o.output_color = 0;
    o.output_bps = 16;
    o.gamm[0] = 1.0;
    o.gamm[1] = 1.0;
    o.no_auto_bright = 1;
    o.highlight = 0;
    o.adjust_maximum_thr = 0.0f;
    o.half_size = 0;
    o.use_fuji_rotate = 0;
    for (const DemosaicName& n : kDemosaics) {
        if (n.method == params.demosaic) {
            o.user_qual = n.libraw_quality;
        }
    }
    if (int rc = raw.dcraw_process(); rc != LIBRAW_SUCCESS) {
        return libraw_error(path, "demosaicing", rc);
    }
    if (d.errors.count > 0) {
        return make_error(ErrorCode::kCorruptData, path, d.errors.first);
    }
    int rc = LIBRAW_SUCCESS;
    std::unique_ptr<libraw_processed_image_t, void (*)(libraw_processed_image_t*)> mem(
        raw.dcraw_make_mem_image(&rc), LibRaw::dcraw_clear_mem);
    if (!mem || rc != LIBRAW_SUCCESS) {
        return libraw_error(path, "making the image", rc == LIBRAW_SUCCESS ? -1 : rc);
    }
    const bool swap = (flip & 4) != 0;
    const int w = mem->width;
    const int h = mem->height;
    if (mem->type != LIBRAW_IMAGE_BITMAP || mem->colors != 3 || mem->bits != 16 ||
        w != (swap ? vis_h : vis_w) || h != (swap ? vis_w : vis_h)) {
        return make_error(ErrorCode::kUnsupported,
                          path,
                          "LibRaw produced a " + std::to_string(w) + "x" + std::to_string(h) +
                              " image with " + std::to_string(mem->colors) +
                              " colours, not the expected 3-colour visible area");
    }
    out.camera.width = w;
    out.camera.height = h;
    out.camera.channels = 3;
    out.camera.bits = 16;
    const size_t n = static_cast<size_t>(w) * h * 3;
    out.camera.data.resize(n);
    const auto* px = reinterpret_cast<const uint16_t*>(mem->data);
    std::copy(px, px + n, out.camera.data.begin());

    // The mask, through the same rotation LibRaw's copy_mem_image applies (its flip_index).
    out.clipped.assign(n, 0);
    const bool by_value = clip[0].empty();
    const double value_level = params.clip_fraction * 65535.0;
    for (int row = 0; row < h; ++row) {
        for (int col = 0; col < w; ++col) {
            int r = row;
            int c = col;
            if (flip & 4) {
                std::swap(r, c);
            }
            if (flip & 2) {
                r = vis_h - 1 - r;
            }
            if (flip & 1) {
                c = vis_w - 1 - c;
            }
            const size_t src = static_cast<size_t>(r) * vis_w + c;
            const size_t dst = (static_cast<size_t>(row) * w + col) * 3;
            for (size_t ch = 0; ch < 3; ++ch) {
                out.clipped[dst + ch] =
                    by_value ? out.camera.data[dst + ch] >= value_level : clip[ch][src];
            }
        }
    }
    if (by_value) {
        out.info.clipped_sites =
            static_cast<size_t>(std::count(out.clipped.begin(), out.clipped.end(), uint8_t{1}));
    }
    return out;
}

}  // namespace

Result<RawImage> read_raw(const std::string& path, const RawReadParams& params) {
    HDR_RETURN_IF_ERROR(params.validate());
    try {
        return read_raw_unguarded(path, params);
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kUnsupported, path, "out of memory while decoding");
    } catch (const std::exception& e) {
        return make_error(ErrorCode::kInternal, path, std::string("LibRaw: ") + e.what());
    } catch (...) {
        return make_error(ErrorCode::kInternal, path, "LibRaw failed");
    }
}

Result<WhiteBalance> parse_white_balance(const std::string& text) {
    WhiteBalance wb;
    if (text == "as-shot") {
        wb.mode = WhiteBalanceMode::kAsShot;
        return wb;
    }
    if (text == "daylight") {
        wb.mode = WhiteBalanceMode::kDaylight;
        return wb;
    }
    if (text == "none") {
        wb.mode = WhiteBalanceMode::kNone;
        return wb;
    }
    std::stringstream ss(text);
    std::vector<double> v;
    for (std::string item; std::getline(ss, item, ',');) {
        char* end = nullptr;
        const double x = std::strtod(item.c_str(), &end);
        if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(x) || x <= 0) {
            v.clear();
            break;
        }
        v.push_back(x);
    }
    if (v.size() != 3) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "white balance '" + text +
                              "': use as-shot, daylight, none, or three positive multipliers "
                              "R,G,B");
    }
    wb.mode = WhiteBalanceMode::kCustom;
    wb.multipliers = {v[0] / v[1], 1.0, v[2] / v[1]};
    return wb;
}

Result<std::array<double, 3>> white_balance_multipliers(const RawInfo& info,
                                                        const WhiteBalance& wb) {
    switch (wb.mode) {
        case WhiteBalanceMode::kAsShot:
            if (!info.has_as_shot) {
                return make_error(ErrorCode::kInvalidData,
                                  "",
                                  "no as-shot white balance in the file: use --wb daylight, none "
                                  "or R,G,B");
            }
            return info.as_shot;
        case WhiteBalanceMode::kDaylight:
            return info.daylight;
        case WhiteBalanceMode::kNone:
            return std::array<double, 3>{1, 1, 1};
        case WhiteBalanceMode::kCustom:
            return std::array<double, 3>{
                wb.multipliers[0] / wb.multipliers[1], 1.0, wb.multipliers[2] / wb.multipliers[1]};
    }
    return std::array<double, 3>{1, 1, 1};
}

Image camera_to_rec709(const Image& camera,
                       const std::array<double, 3>& wb,
                       const std::array<double, 9>& rgb_cam) {
    HDR_CHECK(camera.channels() == 3) << "camera RGB has 3 channels, not " << camera.channels();
    Image out(camera.width(), camera.height(), 3);
    float m[9];
    for (size_t i = 0; i < 3; ++i) {
        for (size_t j = 0; j < 3; ++j) {
            m[3 * i + j] = static_cast<float>(rgb_cam[3 * i + j] * wb[j]);
        }
    }
    const std::span<const float> in = camera.data();
    const std::span<float> o = out.data();
    for (size_t p = 0; p < in.size(); p += 3) {
        const float r = in[p];
        const float g = in[p + 1];
        const float b = in[p + 2];
        o[p] = m[0] * r + m[1] * g + m[2] * b;
        o[p + 1] = m[3] * r + m[4] * g + m[5] * b;
        o[p + 2] = m[6] * r + m[7] * g + m[8] * b;
    }
    return out;
}

Result<Image> read_raw_rec709(const std::string& path,
                              const WhiteBalance& wb,
                              const RawReadParams& params) {
    HDR_ASSIGN_OR_RETURN(RawImage raw, read_raw(path, params));
    Result<std::array<double, 3>> mul = white_balance_multipliers(raw.info, wb);
    if (!mul.ok()) {
        return mul.error().with_context(path);
    }
    Image camera(raw.camera.width, raw.camera.height, 3);
    const std::span<float> c = camera.data();
    for (size_t i = 0; i < c.size(); ++i) {
        c[i] = static_cast<float>(raw.camera.data[i] / 65535.0);
    }
    return camera_to_rec709(camera, *mul, raw.info.rgb_cam);
}

}  // namespace hdr::io
