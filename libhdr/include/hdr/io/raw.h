// SPDX-License-Identifier: MIT
#pragma once

/// Camera raw files through LibRaw (Debian's libraw-dev, 0.20): the linear sensor data of a
/// CR2, CR3 (where LibRaw 0.20 decodes it), NEF, ARW, DNG or any other format LibRaw reads,
/// demosaiced, with the black and white level, white balance, colour matrix and exposure the
/// file records, and a mask of the samples that sensor clipping touched.
///
/// Use this for: raw brackets to merge (hdr/pipeline/raw_stack.h does it from paths) and
/// single raw frames as linear Rec.709 (read_raw_rec709). Not for: JPEG/TIFF frames
/// (hdr/io/image_io.h, io::read_stack_images), or rendering choices (no tone curve, no
/// highlight reconstruction, no noise reduction: the output is scene-linear).
///
/// What read_raw returns, per pixel and camera channel c (R, G, B of the sensor's filters):
///   v_c = (raw_c − black_c) / (white − black_c), demosaiced by LibRaw, stored as 16 bits
///   (round(v_c · 65535) as LibRaw scales it; 0 is the black level, 65535 the white level)
/// with *no* white balance and *no* colour matrix applied, so that a merge of several frames
/// works on the sensor's own linear values and clipping stays per channel; white balance and
/// LibRaw's rgb_cam matrix are applied once, after merging (camera_to_rec709). LibRaw is asked
/// for exactly that: user_mul = 1 (no balance, so no channel is scaled past the white level
/// before clipping), raw colour, 16-bit linear output (gamma 1, no auto-brightening),
/// highlight mode "clip" and adjust_maximum_thr = 0 (the file's white level is kept even
/// when a frame never reaches it: LibRaw's default would lower it to the frame's brightest
/// value, making every frame's brightest pixel "white").
///
/// The clipped mask. A CFA site is clipped when raw >= black + clip_fraction · (white − black).
/// Demosaicing spreads a clipped site's wrong value to its neighbours, so the mask is made
/// in the CFA before demosaicing and widened by the interpolation's footprint: camera channel
/// c of pixel p is marked when a clipped site *of colour c* lies within `clip_radius` pixels
/// (a (2r+1)² window; 3 covers AHD's 5-tap green filter and its 3×3 colour-difference and
/// homogeneity steps, and bilinear's 3×3). Only the same colour is taken into account, so a
/// frame whose red clipped in a highlight still gives that highlight's green and blue (the
/// merge's zero weight is per channel). The cross-channel terms of AHD (the red Laplacian in
/// the green estimate) are not masked; what that costs where only red or blue clipped is
/// measured by the raw tests (docs/measurements.md #17).
///
/// Errors name the file: kIoError (missing file, a directory, a read that fails), kUnsupported
/// ("not a raw file LibRaw can decode", a format LibRaw 0.20 lacks, e.g. some CR3), kCorruptData
/// (data LibRaw cannot unpack, e.g. a truncated file), kInvalidData (no white level, a black
/// level at or above it). LibRaw's own exceptions never escape. Thread-safe (LibRaw's
/// thread-safe build, one LibRaw object per call).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/io/exif.h"

namespace hdr::io {

/// Whether `path`'s extension (case-insensitive) is a raw format: .dng .cr2 .cr3 .crw .nef .nrw
/// .arw .srf .sr2 .orf .rw2 .raf .pef .srw .3fr .erf .kdc .dcr .mrw .x3f .iiq .rwl .mos.
bool is_raw_extension(const std::string& path);

/// LibRaw's demosaicing methods (its user_qual 0, 1, 2, 3, 4, 11, 12).
enum class Demosaic { kLinear, kVng, kPpg, kAhd, kDcb, kDht, kAahd };

/// "linear", "vng", "ppg", "ahd", "dcb", "dht", "aahd"; an unknown name is kInvalidArgument
/// listing them.
Result<Demosaic> parse_demosaic(const std::string& name);
const char* to_string(Demosaic d);

struct RawReadParams {
    Demosaic demosaic = Demosaic::kAhd;  ///< LibRaw's default and its usual choice
    /// A site at or above black + clip_fraction · (white − black) is clipped. In (0, 1]. Below
    /// 1 so that a saturated sensor's values, which scatter a little below the white level
    /// (read noise added after the well is full), count as clipped.
    double clip_fraction = 0.99;
    /// How far (pixels) a clipped site marks its colour's channel in the demosaiced image.
    /// >= 0; see the file comment.
    int clip_radius = 3;

    Result<void> validate() const;
};

/// What a raw file records, as LibRaw reads it (before any processing).
struct RawInfo {
    std::string make;
    std::string model;
    int width = 0;   ///< of the demosaiced image (after the file's rotation)
    int height = 0;  ///< of the demosaiced image
    /// The CFA's 2×2 pattern (e.g. "RGGB"), "X-Trans", or "none" (a linear DNG, Foveon).
    std::string cfa;
    std::array<double, 3> black = {0, 0, 0};  ///< raw units, per camera channel R, G, B
    double white = 0;                         ///< raw units (the file's white level)
    /// Time, f-number and ISO (LibRaw's shutter, aperture, iso_speed; unset where 0).
    ExposureInfo exposure;
    /// The camera's white balance as shot, multipliers for R, G, B normalised to G = 1
    /// (LibRaw's cam_mul; DNG: 1 / AsShotNeutral). has_as_shot is false when the file has none.
    std::array<double, 3> as_shot = {1, 1, 1};
    bool has_as_shot = false;
    /// Daylight multipliers from the colour matrix (LibRaw's pre_mul), normalised to G = 1.
    std::array<double, 3> daylight = {1, 1, 1};
    /// LibRaw's rgb_cam, row-major: white-balanced camera RGB -> linear sRGB (Rec.709
    /// primaries, D65), computed by LibRaw from the file's (or its own table's) colour matrix,
    /// rows summing to 1 (white stays white).
    std::array<double, 9> rgb_cam = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    /// CFA sites at or above the clip level (read_raw only).
    size_t clipped_sites = 0;

    std::string to_string() const;
};

/// A demosaiced raw frame in the sensor's linear camera RGB (see the file comment).
struct RawImage {
    CodeImage camera;  ///< 16 bits, 3 channels (camera R, G, B), 0 = black, 65535 = white
    /// One byte per sample of `camera` (same layout): 1 where sensor clipping reached the
    /// sample (its value is a lower bound, to get zero weight in a merge), else 0.
    std::vector<uint8_t> clipped;
    RawInfo info;
};

/// The metadata only (LibRaw open_file, no unpacking): cheap, for a stack's exposure table.
/// Errors as read_raw's.
Result<RawInfo> read_raw_info(const std::string& path);

/// Reads, unpacks and demosaics `path` (see the file comment). Errors: see the file comment,
/// and kInvalidArgument for invalid params.
Result<RawImage> read_raw(const std::string& path, const RawReadParams& params = {});

/// The white balance applied to camera RGB before rgb_cam.
enum class WhiteBalanceMode {
    kAsShot,    ///< RawInfo::as_shot (the camera's choice when the picture was taken)
    kDaylight,  ///< RawInfo::daylight (from the colour matrix, D65)
    kNone,      ///< 1, 1, 1 (camera RGB as recorded)
    kCustom,    ///< WhiteBalance::multipliers
};

struct WhiteBalance {
    WhiteBalanceMode mode = WhiteBalanceMode::kAsShot;
    std::array<double, 3> multipliers = {1, 1, 1};  ///< for kCustom: R, G, B, finite, > 0
};

/// "as-shot", "daylight", "none", or three multipliers "R,G,B" (finite, > 0). Errors
/// (kInvalidArgument) quote the text and list the names.
Result<WhiteBalance> parse_white_balance(const std::string& text);

/// The multipliers `wb` means for a file with `info`, normalised to G = 1. kInvalidData for
/// kAsShot when the file records no as-shot balance ("no as-shot white balance: use --wb
/// daylight"; the caller adds the file name).
Result<std::array<double, 3>> white_balance_multipliers(const RawInfo& info,
                                                        const WhiteBalance& wb);

/// Linear Rec.709 from linear camera RGB (3 channels): out = rgb_cam · diag(wb) · camera, per
/// pixel. Negative results (out-of-gamut colours) are kept. Preconditions (HDR_CHECK): 3
/// channels.
Image camera_to_rec709(const Image& camera,
                       const std::array<double, 3>& wb,
                       const std::array<double, 9>& rgb_cam);

/// One raw frame as linear Rec.709 float (camera_to_rec709 of read_raw's data / 65535, so that
/// the white level is 1 before white balance), with balance `wb`. Errors: read_raw's and
/// white_balance_multipliers' (naming the file).
Result<Image> read_raw_rec709(const std::string& path,
                              const WhiteBalance& wb = {},
                              const RawReadParams& params = {});

}  // namespace hdr::io
