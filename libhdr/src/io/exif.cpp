// SPDX-License-Identifier: MIT
#include "hdr/io/exif.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <utility>

#include <exiv2/exiv2.hpp>

#include "hdr/io/image_io.h"

#include "io/sniff_impl.h"

namespace hdr::io {
namespace {

void init_exiv2_once() {
    static std::once_flag once;
    std::call_once(once, [] {
        // exiv2 reports broken maker notes ("Directory Canon with 5632 entries considered
        // invalid") on stderr through a process-wide handler; libhdr never prints.
        Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
        // The XMP toolkit must be initialised once before concurrent use (exiv2 docs).
        Exiv2::XmpParser::initialize();
    });
}

std::optional<double> positive(double v) {
    if (std::isfinite(v) && v > 0.0) {
        return v;
    }
    return std::nullopt;
}

/// A tag's first value in double precision (toFloat() would round 1/30 to float).
std::optional<double> tag_double(const Exiv2::ExifData& exif, const char* key) {
    auto it = exif.findKey(Exiv2::ExifKey(key));
    if (it == exif.end() || it->count() == 0) {
        return std::nullopt;
    }
    double v;
    if (it->typeId() == Exiv2::unsignedRational || it->typeId() == Exiv2::signedRational) {
        const Exiv2::Rational r = it->toRational(0);
        if (r.second == 0) {
            return std::nullopt;
        }
        v = static_cast<double>(r.first) / r.second;
    } else {
        v = static_cast<double>(it->toLong(0));
    }
    return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

/// A tag's value when positive (times, f-numbers, ISO); APEX values may be negative and are
/// read with tag_double.
std::optional<double> tag_value(const Exiv2::ExifData& exif, const char* key) {
    auto v = tag_double(exif, key);
    return v ? positive(*v) : std::nullopt;
}

std::optional<double> parse_number(const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str()) {
        return std::nullopt;
    }
    while (*end == ' ') {
        ++end;
    }
    return *end == '\0' ? positive(v) : std::nullopt;
}

std::string format_seconds(double t) {
    std::ostringstream s;
    if (t < 1.0) {
        s << "1/" << 1.0 / t << " s";
    } else {
        s << t << " s";
    }
    return s.str();
}

}  // namespace

Result<ExposureInfo> read_exposure_info(const std::string& path) {
    init_exiv2_once();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        return make_error(ErrorCode::kIoError, path, "cannot open: no such file");
    }
    // A file whose content is not what its name says (a text file named .jpg) is named as
    // such here; exiv2 would only say "Failed to read input data".
    if (Result<FileFormat> named = format_from_extension(path); named.ok()) {
        char buf[16] = {};
        std::ifstream in(path, std::ios::binary);
        in.read(buf, sizeof buf);
        const std::string_view head(buf, static_cast<size_t>(in.gcount()));
        const std::optional<FileFormat> sniffed = detail::sniff_format(head);
        if (sniffed != *named && (sniffed || *named != FileFormat::kRgbe)) {
            return make_error(
                ErrorCode::kCorruptData,
                path,
                "not " + detail::a_file_of_format(*named) + ": " + detail::describe_content(head));
        }
    }
    try {
        auto image = Exiv2::ImageFactory::open(path);
        if (image.get() == nullptr) {
            return make_error(ErrorCode::kIoError, path, "cannot read metadata");
        }
        image->readMetadata();
        const Exiv2::ExifData& exif = image->exifData();
        ExposureInfo info;
        if (exif.empty()) {
            return info;
        }
        info.exposure_time = tag_value(exif, "Exif.Photo.ExposureTime");
        if (!info.exposure_time) {
            info.exposure_time = tag_value(exif, "Exif.Image.ExposureTime");
        }
        info.f_number = tag_value(exif, "Exif.Photo.FNumber");
        if (!info.f_number) {
            info.f_number = tag_value(exif, "Exif.Image.FNumber");
        }
        info.shutter_speed_apex = tag_double(exif, "Exif.Photo.ShutterSpeedValue");
        info.aperture_apex = tag_double(exif, "Exif.Photo.ApertureValue");
        for (const char* key : {"Exif.Photo.ISOSpeedRatings", "Exif.Image.ISOSpeedRatings"}) {
            if (auto v = tag_value(exif, key)) {
                info.iso = v;
                info.iso_tag = key;
                break;
            }
        }
        if (!info.iso) {
            // Maker notes: exiv2's isoSpeed() knows where each maker keeps the ISO (Canon
            // compacts: Exif.CanonSi.ISOSpeed, stored as 100/32 · 2^(raw/32), so raw 128 is
            // ISO 50) and its print() decodes the maker's encoding; a value that does not print
            // as a plain number ("Auto") counts as missing.
            auto it = Exiv2::isoSpeed(exif);
            if (it != exif.end()) {
                if (auto v = parse_number(it->print(&exif))) {
                    info.iso = v;
                    info.iso_tag = it->key();
                }
            }
        }
        return info;
    } catch (const Exiv2::AnyError& e) {
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot read metadata: ") + e.what());
    } catch (const std::exception& e) {
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot read metadata: ") + e.what());
    }
}

Result<double> exposure_value(double seconds, double iso, double f_number) {
    auto check = [](const char* name, double v) -> Result<void> {
        if (!std::isfinite(v) || v <= 0.0) {
            std::ostringstream s;
            s << name << " " << v << " is not finite and positive";
            return make_error(ErrorCode::kInvalidArgument, "exposure value", s.str());
        }
        return {};
    };
    HDR_RETURN_IF_ERROR(check("exposure time (s)", seconds));
    HDR_RETURN_IF_ERROR(check("ISO", iso));
    HDR_RETURN_IF_ERROR(check("f-number", f_number));
    return seconds * iso / (f_number * f_number);
}

Result<std::vector<double>> relative_exposures(std::span<const std::string> paths,
                                               std::span<const ExposureInfo> infos,
                                               std::vector<std::string>* notes) {
    HDR_CHECK(paths.size() == infos.size() && !paths.empty());
    const size_t n = paths.size();
    // Half a stop: the usual tolerance between a rational tag and its rounded APEX twin.
    const double kHalfStop = 0.5;
    size_t with_f = 0;
    size_t with_iso = 0;
    for (size_t k = 0; k < n; ++k) {
        const ExposureInfo& in = infos[k];
        if (!in.exposure_time) {
            return make_error(ErrorCode::kInvalidData,
                              paths[k],
                              "no exposure time in the metadata (give --times or a stack file)");
        }
        if (in.shutter_speed_apex) {
            const double apex_t = std::exp2(-*in.shutter_speed_apex);
            if (std::abs(std::log2(apex_t / *in.exposure_time)) > kHalfStop) {
                return make_error(ErrorCode::kInvalidData,
                                  paths[k],
                                  "contradictory metadata: ExposureTime " +
                                      format_seconds(*in.exposure_time) +
                                      " but ShutterSpeedValue says " + format_seconds(apex_t));
            }
        }
        if (in.f_number && in.aperture_apex) {
            const double apex_n = std::exp2(*in.aperture_apex / 2.0);
            // N² is the exposure factor, so compare stops of N² (2 log2 N).
            if (std::abs(2.0 * std::log2(apex_n / *in.f_number)) > kHalfStop) {
                std::ostringstream msg;
                msg << "contradictory metadata: FNumber f/" << *in.f_number
                    << " but ApertureValue says f/" << apex_n;
                return make_error(ErrorCode::kInvalidData, paths[k], msg.str());
            }
        }
        with_f += in.f_number.has_value();
        with_iso += in.iso.has_value();
    }
    auto partial = [&](const char* what, auto has) -> Result<void> {
        for (size_t k = 0; k < n; ++k) {
            if (!has(infos[k])) {
                return make_error(ErrorCode::kInvalidData,
                                  paths[k],
                                  std::string("no ") + what +
                                      " in the metadata, but other frames have one (give "
                                      "--times or a stack file with effective exposures)");
            }
        }
        return {};
    };
    if (with_f != 0 && with_f != n) {
        HDR_RETURN_IF_ERROR(
            partial("FNumber", [](const ExposureInfo& i) { return i.f_number.has_value(); }));
    }
    if (with_iso != 0 && with_iso != n) {
        HDR_RETURN_IF_ERROR(
            partial("ISO", [](const ExposureInfo& i) { return i.iso.has_value(); }));
    }
    if (notes && with_f == 0) {
        notes->push_back("no FNumber in any frame: assuming the aperture did not change");
    }
    if (notes && with_iso == 0) {
        notes->push_back("no ISO in any frame: assuming the ISO did not change");
    }
    std::vector<double> e(n);
    for (size_t k = 0; k < n; ++k) {
        // e_k = t_k · (ISO_k / ISO_0) · (N_0 / N_k)²: H with ISO and N relative to frame 0's
        // (exactly t_k when they do not change).
        const double iso = with_iso == n ? *infos[k].iso / *infos[0].iso : 1.0;
        const double f_number = with_f == n ? *infos[k].f_number / *infos[0].f_number : 1.0;
        Result<double> v = exposure_value(*infos[k].exposure_time, iso, f_number);
        if (!v.ok()) {
            return v.error().with_context(paths[k]);
        }
        e[k] = *v;
    }
    HDR_RETURN_IF_ERROR(check_exposure_values(paths, e));
    return e;
}

Result<std::vector<double>> exposures_from_exif(std::span<const std::string> paths,
                                                std::vector<std::string>* notes) {
    std::vector<ExposureInfo> infos;
    for (const std::string& p : paths) {
        HDR_ASSIGN_OR_RETURN(ExposureInfo info, read_exposure_info(p));
        infos.push_back(std::move(info));
    }
    return relative_exposures(paths, infos, notes);
}

Result<void> check_exposure_values(std::span<const std::string> paths,
                                   std::span<const double> values) {
    HDR_CHECK(paths.size() == values.size());
    for (size_t k = 0; k < values.size(); ++k) {
        if (!(values[k] > 0.0) || !std::isfinite(values[k])) {
            return make_error(
                ErrorCode::kInvalidData, paths[k], "exposure value must be positive and finite");
        }
    }
    if (values.size() < 2) {
        return {};
    }
    // Frames that share an exposure are data (they average noise); only a stack with no two
    // different exposures has no dynamic range to recover.
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    if (*hi - *lo <= 1e-3 * *hi) {
        std::ostringstream msg;
        msg << "all " << values.size() << " frames have the same exposure value (" << *lo
            << "): merging needs at least two different exposures (correct the times, or check "
               "for ISO changes cancelling shutter changes)";
        return make_error(ErrorCode::kInvalidData, paths[0], msg.str());
    }
    return {};
}

Result<double> parse_seconds(const std::string& text) {
    auto bad = [&] {
        return make_error(
            ErrorCode::kInvalidArgument,
            "",
            "bad exposure time '" + text + "' (expected seconds, e.g. 0.004 or 1/250)");
    };
    const size_t slash = text.find('/');
    if (slash == std::string::npos) {
        auto v = parse_number(text);
        if (!v || text.find_first_of(" \t") != std::string::npos) {
            return bad();
        }
        return *v;
    }
    auto num = parse_number(text.substr(0, slash));
    auto den = parse_number(text.substr(slash + 1));
    if (!num || !den || text.find_first_of(" \t") != std::string::npos) {
        return bad();
    }
    const double v = *num / *den;
    if (!std::isfinite(v) || v <= 0.0) {
        return bad();
    }
    return v;
}

}  // namespace hdr::io
