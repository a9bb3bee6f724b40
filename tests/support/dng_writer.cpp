// SPDX-License-Identifier: MIT
#include "support/dng_writer.h"

#include <algorithm>
#include <cmath>

#include <tiffio.h>

#include "hdr/core/error.h"
#include "hdr/core/rng.h"

namespace hdr::test {
namespace {

// One standard normal deviate (Box-Muller), from hdr::Rng so that frames are reproducible.
double normal(Rng& rng) {
    const double u1 = std::max(rng.uniform_double(), 1e-300);
    const double u2 = rng.uniform_double();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// libtiff reports through process-wide handlers; the writer returns its reason instead.
thread_local std::string g_tiff_error;

void on_tiff_error(const char* module, const char* fmt, va_list ap) {
    char buf[512];
    vsnprintf(buf, sizeof buf, fmt, ap);
    g_tiff_error = std::string(module ? module : "libtiff") + ": " + buf;
}

void on_tiff_warning(const char*, const char*, va_list) {}

}  // namespace

std::string write_dng(const std::string& path, const DngFrame& f) {
    HDR_CHECK(f.width > 0 && f.height > 0 && f.cfa.size() == size_t(f.width) * f.height);
    TIFFSetErrorHandler(on_tiff_error);
    TIFFSetWarningHandler(on_tiff_warning);
    g_tiff_error.clear();
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    if (!tif) {
        return "cannot open " + path + ": " + g_tiff_error;
    }
    const auto fail = [&](const char* what) {
        TIFFClose(tif);
        return std::string(what) + ": " + g_tiff_error;
    };
    // IFD0 holds the raw CFA image itself (no thumbnail): the simplest DNG LibRaw accepts.
    const uint8_t dng_version[4] = {1, 4, 0, 0};
    const uint16_t cfa_dim[2] = {2, 2};
    const uint8_t cfa_pattern[4] = {0, 1, 1, 2};  // R G / G B
    const float black = static_cast<float>(f.black_level);
    const uint32_t white = static_cast<uint32_t>(f.white_level);
    float matrix[9];
    float neutral[3];
    for (int i = 0; i < 9; ++i) {
        matrix[i] = static_cast<float>(f.color_matrix[static_cast<size_t>(i)]);
    }
    for (int i = 0; i < 3; ++i) {
        neutral[i] = static_cast<float>(f.as_shot_neutral[static_cast<size_t>(i)]);
    }
    const bool ok = TIFFSetField(tif, TIFFTAG_SUBFILETYPE, 0) &&
                    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(f.width)) &&
                    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(f.height)) &&
                    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16) &&
                    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1) &&
                    TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE) &&
                    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, 32803) &&  // CFA
                    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) &&
                    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, static_cast<uint32_t>(f.height)) &&
                    TIFFSetField(tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT) &&
                    TIFFSetField(tif, TIFFTAG_MAKE, f.make.c_str()) &&
                    TIFFSetField(tif, TIFFTAG_MODEL, f.model.c_str()) &&
                    TIFFSetField(tif, TIFFTAG_CFAREPEATPATTERNDIM, cfa_dim) &&
                    TIFFSetField(tif, TIFFTAG_CFAPATTERN, 4, cfa_pattern) &&
                    TIFFSetField(tif, TIFFTAG_DNGVERSION, dng_version) &&
                    TIFFSetField(tif, TIFFTAG_DNGBACKWARDVERSION, dng_version) &&
                    TIFFSetField(tif, TIFFTAG_UNIQUECAMERAMODEL, f.model.c_str()) &&
                    TIFFSetField(tif, TIFFTAG_BLACKLEVEL, 1, &black) &&
                    TIFFSetField(tif, TIFFTAG_WHITELEVEL, 1, &white) &&
                    TIFFSetField(tif, TIFFTAG_COLORMATRIX1, 9, matrix) &&
                    TIFFSetField(tif, TIFFTAG_CALIBRATIONILLUMINANT1, 21) &&  // D65
                    TIFFSetField(tif, TIFFTAG_ASSHOTNEUTRAL, 3, neutral) &&
                    TIFFSetField(tif, TIFFTAG_EXIFIFD, static_cast<uint64_t>(0));
    if (!ok) {
        return fail("setting the DNG tags");
    }
    std::vector<uint16_t> row(static_cast<size_t>(f.width));
    for (int y = 0; y < f.height; ++y) {
        std::copy_n(f.cfa.begin() + static_cast<ptrdiff_t>(y) * f.width, f.width, row.begin());
        if (TIFFWriteScanline(tif, row.data(), static_cast<uint32_t>(y), 0) < 0) {
            return fail("writing the CFA rows");
        }
    }
    // The exposure goes in an EXIF IFD, as cameras write it: IFD0 first, then the EXIF
    // directory, then IFD0 again with the EXIF directory's offset (libtiff's documented order).
    if (!TIFFWriteDirectory(tif)) {
        return fail("writing IFD0");
    }
    if (TIFFCreateEXIFDirectory(tif) != 0) {
        return fail("creating the EXIF IFD");
    }
    const uint16_t iso = static_cast<uint16_t>(f.iso);
    if (!TIFFSetField(tif, EXIFTAG_EXPOSURETIME, f.exposure_time) ||
        !TIFFSetField(tif, EXIFTAG_FNUMBER, f.f_number) ||
        !TIFFSetField(tif, EXIFTAG_ISOSPEEDRATINGS, 1, &iso)) {
        return fail("setting the EXIF tags");
    }
    uint64_t exif_offset = 0;
    if (!TIFFWriteCustomDirectory(tif, &exif_offset)) {
        return fail("writing the EXIF IFD");
    }
    if (!TIFFSetDirectory(tif, 0) || !TIFFSetField(tif, TIFFTAG_EXIFIFD, exif_offset) ||
        !TIFFWriteDirectory(tif)) {
        return fail("linking the EXIF IFD");
    }
    TIFFClose(tif);
    return g_tiff_error.empty() ? "" : g_tiff_error;
}

std::vector<DngFrame> make_raw_bracket(const Image& radiance, const RawBracketParams& p) {
    HDR_CHECK(radiance.channels() == 3 && radiance.width() % 2 == 0 && radiance.height() % 2 == 0);
    HDR_CHECK(p.isos.empty() || p.isos.size() == p.times.size());
    std::vector<DngFrame> frames;
    const double range = p.white_level - p.black_level;
    for (size_t k = 0; k < p.times.size(); ++k) {
        DngFrame f;
        f.width = radiance.width();
        f.height = radiance.height();
        f.black_level = p.black_level;
        f.white_level = p.white_level;
        f.exposure_time = p.times[k];
        f.iso = p.isos.empty() ? 100 : p.isos[k];
        const double gain = f.iso / 100.0;
        const double e = f.exposure_time * gain;
        Rng rng(p.seed, k);
        f.cfa.resize(static_cast<size_t>(f.width) * f.height);
        for (int y = 0; y < f.height; ++y) {
            for (int x = 0; x < f.width; ++x) {
                const int c = (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);
                const double X = std::max(0.0, static_cast<double>(radiance.at(x, y, c))) * e;
                double x_norm = X;  // fraction of the white level
                if (p.full_well > 0) {
                    const double electrons = X * p.full_well / gain;
                    const double n =
                        electrons + std::sqrt(electrons) * normal(rng) + p.read_noise * normal(rng);
                    x_norm = n * gain / p.full_well;
                }
                const double dn = std::round(p.black_level + x_norm * range);
                f.cfa[static_cast<size_t>(y) * f.width + x] =
                    static_cast<uint16_t>(std::clamp(dn, 0.0, static_cast<double>(p.white_level)));
            }
        }
        frames.push_back(std::move(f));
    }
    return frames;
}

Image make_raw_scene(int width, int height, double range, double highlight) {
    Image img(width, height, 3);
    const double cx = 0.5 * width;
    const double cy = 0.5 * height;
    const double r_hi = 0.12 * std::min(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            // A log-luminance ramp across x spanning `range`, a slower colour wave along y.
            const double u = static_cast<double>(x) / (width - 1);
            const double v = static_cast<double>(y) / (height - 1);
            const double lum = std::pow(range, u) / range;
            const double rgb[3] = {lum * (0.8 + 0.4 * std::sin(3.0 * v)),
                                   lum,
                                   lum * (0.9 + 0.3 * std::cos(2.0 * v + 1.0))};
            // The highlight: a disc with a soft (several-pixel) edge.
            const double d = std::hypot(x - cx, y - cy);
            const double s = std::clamp((r_hi - d) / 3.0 + 0.5, 0.0, 1.0);
            for (int c = 0; c < 3; ++c) {
                img.at(x, y, c) = static_cast<float>((1 - s) * rgb[c] + s * highlight);
            }
        }
    }
    return img;
}

}  // namespace hdr::test
