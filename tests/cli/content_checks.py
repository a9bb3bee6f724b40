#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""CLI tests that check what the tools wrote, not only their exit codes.

Each case runs a tool twice (or more) with one flag changed and checks that the output moved in
the direction the flag's model says, reading the files itself (PNG and PFM decoders below,
Python standard library only):

  tonemap_gamma   tone-map --gamma 1 vs 2.2: a larger gamma (codes = v^(1/G)) brightens every
                  pixel (no code lower), and mid-tones by many codes.
  tonemap_ld_max  tone-map --ld-max 50 vs 400 (Ward, --ld-min 1): in Ward's histogram
                  adjustment display brightness is ln Ld_min + ln(Ld_max/Ld_min) P(B_w), and codes
                  are Ld/Ld_max, so a pixel at cumulative P maps to (Ld_min/Ld_max)^(1-P): a larger
                  Ld_max darkens the median and raises the share of the range the image spans.
  tonemap_bits16  tone-map --bits 16 vs 8: a 16-bit PNG whose codes / 257 round to the 8-bit
                  codes (within one code).
  merge_mean      hdr-merge --mean log vs arithmetic, both with one response (--response-in):
                  per sample the weighted geometric mean is at most the weighted arithmetic mean
                  (Jensen), and below it where the frames disagree.
  merge_equal     hdr-merge --equal-frame-weights vs default, same response: the weight map
                  (--weights-out, sum of w(z) x frame weight) with frame weights 1 is at least
                  the one with frame weights dt/max dt <= 1 everywhere and larger somewhere, and
                  the radiance maps differ but agree to within 0.3 in ln on well-exposed pixels.

Usage: content_checks.py CASE --tool PATH --data SHARED_DATA --samples SAMPLES_DIR --work DIR
"""
import argparse
import math
import os
import shutil
import struct
import subprocess
import sys
import zlib


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def run(args, cwd):
    print("$ " + " ".join(args), flush=True)
    p = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    sys.stdout.write(p.stdout + p.stderr)
    if p.returncode != 0:
        fail("exit code %d" % p.returncode)


def read_png(path):
    """(width, height, channels, bit depth, flat list of samples) of a non-interlaced PNG."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + " is not a PNG")
    pos, idat, head = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = head
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    if interlace or depth not in (8, 16):
        fail(path + ": unsupported PNG layout")
    bpp = channels * depth // 8
    stride = width * bpp
    raw = zlib.decompress(idat)
    out = bytearray()
    prev = bytearray(stride)
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ftype == 1:
                line[i] = (line[i] + a) & 255
            elif ftype == 2:
                line[i] = (line[i] + b) & 255
            elif ftype == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        out += line
        prev = line
    if depth == 16:
        samples = list(struct.unpack(">%dH" % (len(out) // 2), bytes(out)))
    else:
        samples = list(out)
    return width, height, channels, depth, samples


def read_pfm(path):
    """(width, height, channels, flat list of floats, top row first) of a PFM file."""
    with open(path, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos].decode())
    pos += 1
    channels = 3 if tokens[0] == "PF" else 1
    width, height, scale = int(tokens[1]), int(tokens[2]), float(tokens[3])
    fmt = ("<" if scale < 0 else ">") + "%df" % (width * height * channels)
    vals = struct.unpack(fmt, data[pos:pos + 4 * width * height * channels])
    rows = [vals[(height - 1 - y) * width * channels:(height - y) * width * channels]
            for y in range(height)]
    return width, height, channels, [v for r in rows for v in r]


def median(xs):
    s = sorted(xs)
    return s[len(s) // 2]


def case_tonemap_gamma(a):
    grace = os.path.join(a.data, "hdr", "grace.hdr")
    run([a.tool, grace, "--op", "linear", "--percentile", "99", "--gamma", "1", "-o", "g1.png", "-q"], a.work)
    run([a.tool, grace, "--op", "linear", "--percentile", "99", "--gamma", "2.2", "-o",
         "g22.png", "-q"], a.work)
    w, h, c, _, lo = read_png(os.path.join(a.work, "g1.png"))
    _, _, _, _, hi = read_png(os.path.join(a.work, "g22.png"))
    darker = sum(1 for x, y in zip(lo, hi) if y < x)
    if darker:
        fail("%d samples are darker with --gamma 2.2 than with --gamma 1" % darker)
    mid = [(x, y) for x, y in zip(lo, hi) if 20 <= x <= 128]
    if len(mid) < 100:
        fail("too few mid-tone samples (%d)" % len(mid))
    gain = median([y - x for x, y in mid])
    # v^(1/2.2) - v at v = 20/255 .. 128/255 is 45..74 codes: the median gain is large.
    print("gamma 1 -> 2.2: median mid-tone gain %d codes over %d samples" % (gain, len(mid)))
    if gain < 30:
        fail("--gamma 2.2 raised mid-tones by only %d codes" % gain)


def case_tonemap_ld_max(a):
    grace = os.path.join(a.data, "hdr", "grace.hdr")
    for ld in ("50", "400"):
        run([a.tool, grace, "--ld-min", "1", "--ld-max", ld, "--gamma", "1", "-o", "ld%s.png" % ld,
             "-q"], a.work)
    _, _, _, _, s50 = read_png(os.path.join(a.work, "ld50.png"))
    _, _, _, _, s400 = read_png(os.path.join(a.work, "ld400.png"))
    m50, m400 = median(s50), median(s400)
    print("median code: ld-max 50 -> %d, ld-max 400 -> %d" % (m50, m400))
    if not m400 < m50:
        fail("a larger --ld-max did not darken the median (%d -> %d)" % (m50, m400))
    # (Ld_min/Ld_max)^(1-P) at P = 1/2 is 0.141 and 0.05 of full scale: the median code falls by
    # about that ratio (the histogram ceiling moves it, but not by a factor of 2).
    ratio = (m400 + 0.5) / (m50 + 0.5)
    if not 0.15 < ratio < 0.75:
        fail("median ratio %.2f is far from Ward's sqrt(50/400) = 0.35" % ratio)


def case_tonemap_bits16(a):
    grace = os.path.join(a.data, "hdr", "grace.hdr")
    run([a.tool, grace, "-o", "b8.png", "-q"], a.work)
    run([a.tool, grace, "--bits", "16", "-o", "b16.png", "-q"], a.work)
    w8, h8, c8, d8, s8 = read_png(os.path.join(a.work, "b8.png"))
    w16, h16, c16, d16, s16 = read_png(os.path.join(a.work, "b16.png"))
    if (d8, d16) != (8, 16) or (w8, h8, c8) != (w16, h16, c16):
        fail("bit depths %d/%d or shapes differ" % (d8, d16))
    off = [abs(round(y / 257.0) - x) for x, y in zip(s8, s16)]
    print("--bits 16: max |code16/257 - code8| = %d over %d samples; %d distinct 16-bit codes"
          % (max(off), len(off), len(set(s16))))
    if max(off) > 1:
        fail("16-bit codes disagree with the 8-bit ones by %d codes" % max(off))
    if len(set(s16)) <= len(set(s8)):
        fail("the 16-bit output has no more levels than the 8-bit one")


def stack_args(a):
    return ["--stack", os.path.join(a.samples, "stack.txt"), "-q"]


def case_merge_mean(a):
    run([a.tool] + stack_args(a) + ["--response-out", "r.csv", "-o", "first.pfm"], a.work)
    run([a.tool] + stack_args(a) + ["--response-in", "r.csv", "-o", "arith.pfm"], a.work)
    run([a.tool] + stack_args(a) + ["--response-in", "r.csv", "--mean", "log", "-o", "log.pfm"],
        a.work)
    _, _, _, ar = read_pfm(os.path.join(a.work, "arith.pfm"))
    _, _, _, lg = read_pfm(os.path.join(a.work, "log.pfm"))
    above = [(x, y) for x, y in zip(ar, lg) if y > x * (1 + 1e-5) + 1e-30]
    if above:
        fail("%d samples have log mean > arithmetic mean, e.g. %r" % (len(above), above[0]))
    lower = sum(1 for x, y in zip(ar, lg) if y < x * (1 - 1e-4))
    print("--mean log: %d of %d samples strictly below the arithmetic mean, none above"
          % (lower, len(ar)))
    if lower < len(ar) // 20:
        fail("the log mean is below the arithmetic mean on only %d samples" % lower)


def case_merge_equal(a):
    run([a.tool] + stack_args(a) + ["--response-out", "r.csv", "-o", "first.pfm"], a.work)
    run([a.tool] + stack_args(a) + ["--response-in", "r.csv", "--weights-out", "w_dt.pfm", "-o",
                                    "dt.pfm"], a.work)
    run([a.tool] + stack_args(a) + ["--response-in", "r.csv", "--equal-frame-weights",
                                    "--weights-out", "w_eq.pfm", "-o", "eq.pfm"], a.work)
    _, _, _, wdt = read_pfm(os.path.join(a.work, "w_dt.pfm"))
    _, _, _, weq = read_pfm(os.path.join(a.work, "w_eq.pfm"))
    below = sum(1 for x, y in zip(wdt, weq) if y < x * (1 - 1e-5) - 1e-7)
    if below:
        fail("%d samples have a smaller weight sum with equal frame weights" % below)
    larger = sum(1 for x, y in zip(wdt, weq) if y > x * 1.01)
    if larger < len(wdt) // 10:
        fail("equal frame weights raised the weight sum on only %d samples" % larger)
    _, _, _, rdt = read_pfm(os.path.join(a.work, "dt.pfm"))
    _, _, _, req = read_pfm(os.path.join(a.work, "eq.pfm"))
    logs = [abs(math.log(x / y)) for x, y, w in zip(rdt, req, wdt) if x > 0 and y > 0 and w > 0.5]
    changed = sum(1 for d in logs if d > 1e-4)
    print("--equal-frame-weights: weight sum larger on %d of %d samples; radiance changed on %d "
          "of %d well-weighted samples, median |ln ratio| %.4f"
          % (larger, len(wdt), changed, len(logs), median(logs)))
    if changed < len(logs) // 10:
        fail("equal frame weights changed the radiance on only %d samples" % changed)
    if median(logs) > 0.3:
        fail("the two weightings disagree by a median %.3f in ln" % median(logs))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case")
    p.add_argument("--tool", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--samples", required=True)
    p.add_argument("--work", required=True)
    a = p.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    globals()["case_" + a.case](a)
    print("ok: " + a.case)


if __name__ == "__main__":
    main()
