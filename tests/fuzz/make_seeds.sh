#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates the binary fuzz seeds in corpus/pfm and corpus/exr (the text seeds are written by
# hand). Deterministic; needs a Release build's hdr-convert and OpenEXR's exrmaketiled /
# exrstdattr (Debian package openexr).  Usage: tests/fuzz/make_seeds.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
convert="${1:-$root/build}/apps/hdr-convert"
src="$root/tests/data/io/rgbe"

# PFM: colour little-endian, grey big-endian (with NaN, inf, -0 and a subnormal), colour
# big-endian with a scale other than 1.
python3 - "$here/corpus/pfm" <<'PY'
import math, os, struct, sys
out = sys.argv[1]
os.makedirs(out, exist_ok=True)
def pfm(name, magic, w, h, scale, values, fmt):
    with open(os.path.join(out, name), "wb") as f:
        f.write(b"%s\n%d %d\n%s\n" % (magic, w, h, scale))
        f.write(b"".join(struct.pack(fmt, v) for v in values))
pfm("colour_le_3x2.pfm", b"PF", 3, 2, b"-1.0", [0.1 * i for i in range(18)], "<f")
pfm("grey_be_2x2.pfm", b"Pf", 2, 2, b"1.0", [math.nan, math.inf, -0.0, 1e-40], ">f")
pfm("colour_be_scale_1x3.pfm", b"PF", 1, 3, b"2.5", [1.5, 2.5, 3.5] * 3, ">f")
PY

# EXR: the 16x4 RGBE fixture in several compressions and pixel types, tiled, and with
# string attributes (owner, comments) that the reader carries as metadata.
mkdir -p "$here/corpus/exr"
"$convert" "$src/new_rle_16x4.hdr" "$here/corpus/exr/half_zip_16x4.exr" --half
"$convert" "$src/new_rle_16x4.hdr" "$here/corpus/exr/float_piz_16x4.exr" --float \
  --exr-compression piz
"$convert" "$src/flat_5x3.hdr" "$here/corpus/exr/half_rle_5x3.exr" --exr-compression rle
"$convert" "$src/old_rle_40x3.hdr" "$here/corpus/exr/half_none_40x3.exr" --exr-compression none
"$convert" "$src/mixed_kinds_24x6.hdr" "$here/corpus/exr/half_b44_24x6.exr" --exr-compression b44
exrmaketiled -t 8 8 "$here/corpus/exr/half_zip_16x4.exr" "$here/corpus/exr/tiled_8x8_16x4.exr" \
  >/dev/null
exrstdattr -owner "fuzz seed" -comments "one line
two lines" "$here/corpus/exr/half_rle_5x3.exr" "$here/corpus/exr/attributes_5x3.exr" >/dev/null
