#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Merge a bracket and tone map it: samples/data's six frames (times in its stack.txt) to a
radiance map (response recovered, Debevec & Malik) and a display PNG (Ward with the human
visibility model).   Usage: merge_and_tonemap.py DATA_DIR OUT_DIR"""
import pathlib, sys
from fractions import Fraction

import libhdr

data, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
stack = [line.split() for line in (data / "stack.txt").read_text().splitlines() if line[0] != "#"]
frames, seconds = [data / f for f, _ in stack], [float(Fraction(t)) for _, t in stack]  # "1/64"
radiance, _ = libhdr.merge_files(frames, seconds)
libhdr.write(out / "scene.exr", radiance)
display, report = libhdr.tonemap_ward(radiance, human=True)
libhdr.write(out / "scene.png", display)
print(f"{radiance.shape[1]}x{radiance.shape[0]} radiance map, max {radiance.max():.3g}; human "
      f"model parts applied: {', '.join(k for k, v in report['applied'].items() if v) or 'none'}")
