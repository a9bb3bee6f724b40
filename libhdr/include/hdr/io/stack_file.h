// SPDX-License-Identifier: MIT
#pragma once

/// Text files that describe exposure stacks and batches of them.
///
/// Use this for: `hdr-merge --stack FILE` and `hdr-merge --manifest FILE`. Not for: reading
/// the images (image_io.h, ldr.h) or their EXIF (exif.h).
///
/// Stack file: one frame per line, `IMAGE SECONDS [F_NUMBER [ISO]]`, where SECONDS is a decimal
/// ("0.004") or a fraction ("1/250"). IMAGE may be double-quoted when it contains spaces.
/// Relative paths are relative to the stack file's directory. '#' starts a comment (whole line
/// or trailing); blank lines are ignored. The F_NUMBER and ISO columns, when there, make the
/// exposure value t·ISO/N² (exif.h: relative_exposures); each is on every line or on none, and
/// "unknown", "-", "?" or "n/a" in every line of a column means "not recorded" (held constant).
///
///     # memorial church, f/8
///     memorial0061.png 32
///     memorial0062.png 16
///     "frame three.png" 1/250
///
///     # filename exposure_time_seconds f_number iso    (../shared/data/stacks/*/times.txt)
///     img01.jpg 13.0 2.8 50
///
/// pfstools' hdrgen files (written by jpeg2hdrgen and dcraw2hdrgen, read by pfsinhdrgen) are
/// read too: `IMAGE INVERSE_SECONDS F_NUMBER ISO ND` on every line, told apart by their five
/// fields (or a `.hdrgen` name); the second field is 1/t ("250" for 1/250 s) and the last, a
/// neutral-density filter, must be 0 (other values are refused rather than guessed at).
///
/// Manifest (batch mode): one stack per line, `OUTPUT INPUT...`, with the same quoting,
/// comment and relative-path rules (relative to the manifest's directory). INPUT is either a
/// single stack file (name ending in .txt, .stack or .hdrgen, exposure times from that file) or the
/// images themselves (exposure times from their EXIF):
///
///     out/0001.exr  stacks/0001.txt
///     out/0002.exr  raw/0002_a.jpg raw/0002_b.jpg raw/0002_c.jpg

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/io/exif.h"

namespace hdr::io {

struct StackEntry {
    std::string image;               ///< path, already resolved against the stack file's directory
    double seconds = 0;              ///< exposure time, > 0
    std::optional<double> f_number;  ///< N, when the file records it
    std::optional<double> iso;       ///< ISO speed, when the file records it
    int line = 0;                    ///< 1-based line in the stack file
};

/// Parses stack-file text (either form above). `name` is used in messages ("name:LINE: ...")
/// and to recognise `.hdrgen` files, `base_dir` to resolve relative image paths (empty: leave
/// them as written). Errors (kCorruptData, "name:LINE: reason"): a line with too few or too
/// many fields, or a field count that differs from the first line's, an unterminated quote, a
/// bad time, f-number or ISO, a column recorded on some lines only, a non-zero ND; no entry at
/// all ("name: no images listed").
Result<std::vector<StackEntry>> parse_stack(std::string_view text,
                                            const std::string& name,
                                            const std::string& base_dir);

/// Reads and parses a stack file; relative paths resolve against its directory, and every
/// image must exist. Errors: kIoError if the file is unreadable or an image is missing
/// ("s.txt:3: img99.jpg: no such file (looked for dir/img99.jpg)"), else as parse_stack.
Result<std::vector<StackEntry>> read_stack_file(const std::string& path);

/// The exposure metadata of each entry as io::relative_exposures takes it (time; f-number and
/// ISO when recorded), so that stack files, EXIF and --times go through one rule.
std::vector<ExposureInfo> stack_exposure_infos(std::span<const StackEntry> entries);

/// Reads the frames of a stack with read_ldr (8/16-bit PNG, JPEG, TIFF), in parallel. All
/// must share size, channel count and bit depth. Errors name the file: read_ldr's errors, or
/// kInvalidData "b.jpg: 640x480, but a.jpg is 1024x768" (likewise channels, depth).
Result<std::vector<CodeImage>> read_stack_images(std::span<const std::string> paths);

/// The same frames, the same checks and errors, each in the storage its codes need
/// (core/code_image.h's CodeFrame): JPEG's 8-bit codes as bytes, decoded straight into them,
/// half the memory of read_stack_images' frames. A stack whose frames do not all come as
/// bytes (PNG, TIFF, a JPEG that only OpenCV's decoder takes) has them all in 16-bit storage.
/// What pipeline::merge_stack reads a stack with (issue #17).
Result<std::vector<CodeFrame>> read_stack_frames(std::span<const std::string> paths);

struct ManifestEntry {
    std::string output;               ///< resolved output path
    std::string stack;                ///< resolved stack file, or empty when `images` is used
    std::vector<std::string> images;  ///< resolved image paths (empty when `stack` is used)
    int line = 0;                     ///< 1-based line in the manifest
};

/// Parses manifest text (see the file comment). Errors (kCorruptData, "name:LINE: reason"):
/// a line with no input, two stacks or a stack mixed with images, an output listed twice.
Result<std::vector<ManifestEntry>> parse_manifest(std::string_view text,
                                                  const std::string& name,
                                                  const std::string& base_dir);

/// Reads and parses a manifest file; relative paths resolve against its directory.
Result<std::vector<ManifestEntry>> read_manifest(const std::string& path);

/// A slice of a manifest: every `count`-th entry starting at `index` (0-based).
struct Shard {
    int index = 0;
    int count = 1;
};

/// Parses "I/N" with 0 <= I < N (e.g. "3/16", as in `--shard $SLURM_ARRAY_TASK_ID/16`).
/// Errors (kInvalidArgument) quote the text.
Result<Shard> parse_shard(const std::string& text);

/// The entries of shard `index` of `count`: entries i with i % count == index (0-based), so
/// N machines given shards 0/N .. (N−1)/N cover the manifest once. Precondition (HDR_CHECK):
/// 0 <= index < count.
std::vector<ManifestEntry> shard(const std::vector<ManifestEntry>& entries, int index, int count);

}  // namespace hdr::io
