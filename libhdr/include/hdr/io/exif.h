// SPDX-License-Identifier: MIT
#pragma once

/// Exposure metadata of photographs, read with exiv2, and the relative exposure values of a
/// bracket.
///
/// Use this for: finding the exposure value of each frame of a stack from its EXIF (shutter
/// time, aperture, ISO, including the Canon maker note where compacts keep their ISO), and for
/// checking a set of exposure values however they were obtained. Not for: general metadata
/// copying.
///
/// The exposure value of a frame is proportional to the light reaching the sensor per unit
/// scene radiance, times the gain: H ∝ t · ISO / N² (t in seconds, N the f-number). It is
/// normalised to the first frame's aperture and ISO:
///
///   e_k = t_k · (ISO_k / ISO_0) · (N_0 / N_k)²
///
/// so e_k is "seconds at the first frame's settings", and equals t_k when ISO and aperture do
/// not change (the common case, which then agrees with --times and stack files given in
/// seconds). Merged radiance is relative either way.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/error.h"

namespace hdr::io {

/// What a file's metadata says about its exposure. Unset fields were not found.
struct ExposureInfo {
    std::optional<double> exposure_time;  ///< seconds (Exif.Photo.ExposureTime)
    std::optional<double> f_number;       ///< N (Exif.Photo.FNumber)
    std::optional<double> iso;            ///< ISO speed (standard tag, else maker note)
    std::string iso_tag;  ///< exiv2 key the ISO came from, e.g. Exif.CanonSi.ISOSpeed
    /// APEX values, kept to cross-check the direct tags (Exif.Photo.ShutterSpeedValue,
    /// ApertureValue): t = 2^-Tv, N = 2^(Av/2).
    std::optional<double> shutter_speed_apex;
    std::optional<double> aperture_apex;
};

/// Reads exposure metadata from any file exiv2 understands (JPEG, TIFF, PNG, raw formats).
/// A file with no EXIF at all gives an ExposureInfo with nothing set (not an error). Broken
/// maker notes are skipped (exiv2's warnings are muted: libhdr never prints).
/// Errors: kCorruptData when the content is not what the extension names ("a.jpg: not a JPEG
/// file: a text file (starts 'hello')"); kIoError when the file cannot be opened or is not an
/// image exiv2 can parse, with the path and exiv2's reason. Thread-safe.
/// Note: silences exiv2's process-wide log handler on first use.
Result<ExposureInfo> read_exposure_info(const std::string& path);

/// H = t · ISO / N², proportional to the sensor exposure (photometric exposure t/N² times the
/// gain, ISO 12232): doubling t or ISO, or opening the aperture by one stop (N / √2), doubles
/// it. Units are arbitrary (s · ISO / N²); only ratios between frames matter. The one place
/// libhdr computes it: relative_exposures below passes ISO and N relative to the first frame's.
/// `seconds`, `iso` and `f_number` must be finite and > 0; otherwise kInvalidArgument naming
/// the bad value. When EXIF lacks ISO or aperture, pass the same value for every frame (e.g.
/// 100 and 1).
Result<double> exposure_value(double seconds, double iso, double f_number);

/// Relative exposure values e_k (see the file comment) for frames `paths` with metadata
/// `infos` (same length, ≥ 1).
/// Rules, never a silent guess:
///  - every frame needs an ExposureTime, else kInvalidData naming the file;
///  - FNumber and ISO must be present in all frames or in none; absent in all means "held
///    constant" (factor 1, and a line is added to `notes` if given); present in some only is
///    an error naming the first file without it;
///  - ExposureTime and FNumber must agree with the APEX ShutterSpeedValue / ApertureValue
///    within half a stop when both are present, else an error naming the file (contradictory
///    metadata);
///  - the result passes check_exposure_values.
Result<std::vector<double>> relative_exposures(std::span<const std::string> paths,
                                               std::span<const ExposureInfo> infos,
                                               std::vector<std::string>* notes = nullptr);

/// read_exposure_info for each path, then relative_exposures: the exposure values of a stack
/// from its EXIF alone. Errors name the file.
Result<std::vector<double>> exposures_from_exif(std::span<const std::string> paths,
                                                std::vector<std::string>* notes = nullptr);

/// Checks exposure values from any source: positive and finite, and not all equal (within
/// 0.1% of each other: such a stack has no dynamic range to recover). Frames that share an
/// exposure value are accepted: they are data, averaging noise (the Nikon D90 bracket in
/// ../shared/data/stacks/nikon_d90_night has 4 s at ISO 2500 and 2 s at ISO 5000). Errors
/// (kInvalidData) name the file.
Result<void> check_exposure_values(std::span<const std::string> paths,
                                   std::span<const double> values);

/// Parses a time as a decimal number of seconds ("0.004", "2.5") or a fraction ("1/250");
/// must be positive and finite. Errors (kInvalidArgument) quote the text.
Result<double> parse_seconds(const std::string& text);

}  // namespace hdr::io
