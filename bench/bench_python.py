#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The Python binding's benchmark: what the binding costs beside the bare C++ call, and libhdr
beside OpenCV's Python module, all in this one process on the same inputs.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--runs 5] [--quick]

1. 12-megapixel merge (5 synthetic 8-bit frames, a given gamma-2.2 response): libhdr.merge
   against the same merge_frames call timed in C++ (libhdr._testing.time_merge, inputs
   converted before its clock starts), and cv2.createMergeDebevec on the same frames.
2. 12-megapixel tone map (Ward, and linear): libhdr.tonemap_* on the merge's output (a libhdr
   image: read in place) and on a plain NumPy copy (copied in, then the consuming overload),
   against tonemap_*(const Image&) timed in C++.
3. A 16-megapixel .hdr (written here with libhdr.write): libhdr.read against cv2.imread and
   against io::read_image timed in C++.
4. The shared Memorial stack (if ../shared/data is there): recover_response + merge against
   cv2.createCalibrateDebevec + createMergeDebevec, speed and accuracy (how well each map
   predicts the photographs, Debevec & Malik 1997 section 2.2).

Each measurement is run --runs times, alternating ours and the other side, and the median is
printed, wall and process CPU (all threads) side by side, with the load average before and
after (the project machine is shared).
"""

import argparse
import os
import pathlib
import statistics
import sys
import tempfile
import threading
import time

import numpy as np

import cv2
import libhdr

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "python"))
from reexposure import reexposure_rms  # noqa: E402  (shared with the tests)

T = libhdr._testing


def clock(fn):
    """(wall, cpu) seconds of fn()."""
    c0, t0 = time.process_time(), time.perf_counter()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


def alternate(runs, **sides):
    """Runs each side's timing function in turn, `runs` times; median (wall, cpu) per side."""
    samples = {k: [] for k in sides}
    for _ in range(runs):
        for k, f in sides.items():
            samples[k].append(f())
    return {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
            for k, v in samples.items()}


def report(title, results, base):
    print(f"\n{title}")
    b = results[base]
    for k, (w, c) in results.items():
        if k == base:
            rel = ""
        elif k.startswith("  of which"):  # a part of the line above: its share of the base
            rel = f"   = {100 * w / b[0]:5.1f} % wall, {100 * c / b[1]:5.1f} % cpu of {base}"
        else:
            rel = f"   {100 * (w / b[0] - 1):+6.1f} % wall, {100 * (c / b[1] - 1):+6.1f} % cpu " \
                  f"vs {base}"
        print(f"  {k:<34} wall {w:7.3f} s   cpu {c:7.3f} s{rel}")


def synthetic_frames(width, height, frames=5, gamma=2.2, seed=42):
    """Like bench/bench_merge.cpp: ~12 stops left to right with a +-30% texture, exposures
    1/16 .. 16 s two stops apart, through a gamma response."""
    rng = np.random.default_rng(seed)
    times = [2.0 ** (2 * k - 4) for k in range(frames)]
    x = np.exp2(12.0 * np.arange(width) / width - 8.0, dtype=np.float32)
    y = (1.0 + 0.5 * np.arange(height, dtype=np.float32) / height)[:, None]
    out = []
    radiance = (x[None, :] * y)[..., None] * np.array([1.0, 0.8, 0.6], np.float32)
    radiance = radiance * (0.7 + 0.6 * rng.random((height, width, 3), dtype=np.float32))
    for t in times:
        v = np.minimum(1.0, radiance * np.float32(t)) ** np.float32(1 / gamma)
        out.append(np.round(255 * v).astype(np.uint8))
    z = np.maximum(np.arange(256), 0.5) / 255.0
    curve = np.repeat((gamma * np.log(z))[:, None], 3, axis=1)
    return out, times, curve


def bench_merge(runs, width, height):
    frames, times, curve = synthetic_frames(width, height)
    print(f"merge: {len(frames)} frames of {width}x{height} ({width * height / 1e6:.1f} MP)")
    bgr = [np.ascontiguousarray(f[..., ::-1]) for f in frames]
    cv_times = np.array(times, np.float32)
    cv_response = np.exp(curve[:, ::-1]).astype(np.float32).reshape(256, 1, 3)
    libhdr.merge(frames, times, curve)  # warm up (allocator, TBB threads)
    res = alternate(runs,
                    cpp=lambda: T.time_merge(frames, times, curve),
                    python=lambda: clock(lambda: libhdr.merge(frames, times, curve)),
                    **{"  of which uint8 -> CodeImage": lambda: T.time_frames_conversion(frames),
                       "cpp from 8-bit buffers": lambda: T.time_merge(frames, times, curve, True)})
    mp = f"{width * height / 1e6:.0f} MP"
    report(f"{mp} merge (given response): binding vs C++ call", res, "cpp")
    print("  (cpp: merge_frames on CodeImages, 16-bit storage, already in memory. 'cpp from\n"
          "   8-bit buffers': a C++ program holding the same 8-bit frames, merged in place\n"
          "   through CodeViews, as the binding does with C-contiguous uint8 arrays; the\n"
          "   uint8 -> CodeImage row is what a widening copy would cost, which neither pays.)")
    base = res["cpp from 8-bit buffers"]
    print(f"  binding vs the same C++ call (8-bit views): {100 * (res['python'][0] / base[0] - 1):+.1f} %"
          f" wall, {100 * (res['python'][1] / base[1] - 1):+.1f} % cpu")
    res = alternate(max(1, runs // 2),
                    python=lambda: clock(lambda: libhdr.merge(frames, times, curve)),
                    **{"cv2.createMergeDebevec": lambda: clock(
                        lambda: cv2.createMergeDebevec().process(bgr, cv_times, cv_response))})
    report(f"{mp} merge: libhdr vs OpenCV (same frames, same response)", res, "python")
    radiance, _ = libhdr.merge(frames, times, curve)
    return radiance


def bench_two_threads(runs, width, height):
    """#16's criterion, as a measurement (not a timed test): two Python threads each running a
    single-threaded merge take less than twice one such merge when the GIL is released."""
    frames, times, curve = synthetic_frames(width, height)

    def in_threads(n):
        ts = [threading.Thread(target=lambda: libhdr.merge(frames, times, curve, threads=1))
              for _ in range(n)]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        return time.perf_counter() - t0

    in_threads(1)  # warm up
    one = statistics.median(in_threads(1) for _ in range(runs))
    two = statistics.median(in_threads(2) for _ in range(runs))
    print(f"\nGIL: one single-threaded merge {one:.3f} s wall, two at once in two threads "
          f"{two:.3f} s = {two / one:.2f}x (2.00x would mean the GIL serialises them; the "
          f"load average is {os.getloadavg()[0]:.2f}, and two cores are needed for ~1x)")


def bench_tonemap(runs, radiance):
    h, w = radiance.shape[:2]
    foreign = np.array(radiance)  # plain NumPy memory
    for name, cpp, py in (
            ("Ward histogram adjustment", lambda a: T.time_tonemap_ward(a),
             lambda a: libhdr.tonemap_ward(a)),
            ("Ward with the human visibility model", lambda a: T.time_tonemap_ward(a, True),
             lambda a: libhdr.tonemap_ward(a, human=True)),
            ("linear (whole range)", lambda a: T.time_tonemap_linear(a),
             lambda a: libhdr.tonemap_linear(a))):
        py(radiance)
        res = alternate(runs,
                        cpp=lambda: cpp(radiance),
                        **{"python, libhdr array (in place)": lambda: clock(lambda: py(radiance)),
                           "python, NumPy array (copied in)": lambda: clock(lambda: py(foreign))})
        report(f"{w * h / 1e6:.0f} MP tone map, {name}: binding vs C++ call", res, "cpp")


def bench_read(runs, width, height, directory):
    rng = np.random.default_rng(7)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    base = np.exp2(16 * xx / width - 8) * (1 + 0.5 * np.sin(yy / 40))
    img = (base[..., None] * (0.8 + 0.4 * rng.random((height, width, 3), dtype=np.float32)))
    path = pathlib.Path(directory) / "bench16mp.hdr"
    libhdr.write(path, img.astype(np.float32))
    size = path.stat().st_size / 2**20
    print(f"\nread: {path.name}, {width}x{height} ({width * height / 1e6:.0f} MP), {size:.0f} MB "
          "RLE RGBE, in the page cache")
    ours, _ = libhdr.read(path)
    theirs = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert ours.shape == theirs.shape
    res = alternate(runs,
                    python=lambda: clock(lambda: libhdr.read(path)),
                    cpp=lambda: T.time_read(str(path)),
                    **{"cv2.imread": lambda: clock(lambda: cv2.imread(str(path),
                                                                      cv2.IMREAD_UNCHANGED))})
    report(f"{width * height / 1e6:.0f} MP .hdr read: libhdr.read vs cv2.imread (and the C++ "
           "call)", res, "python")
    (pw, pc), (cw, cc) = res["python"], res["cv2.imread"]
    print(f"  cv2.imread / libhdr.read: {cw / pw:.2f}x wall, {cc / pc:.2f}x cpu "
          "(target: >= 2x)")
    path.unlink()


def bench_memorial(runs, shared):
    stack = shared / "stacks" / "memorial"
    if not (stack / "times.txt").exists():
        print(f"\n(memorial: {stack} not found, skipped)")
        return
    rows = [l.split() for l in (stack / "times.txt").read_text().splitlines()
            if l and l[0] != "#"]
    paths = [str(stack / f) for f, _ in rows]
    times = [float(t) for _, t in rows]
    frames = [libhdr.read_codes(p) for p in paths]
    bgr = [cv2.imread(p) for p in paths]
    cv_times = np.array(times, np.float32)
    pad = np.zeros(frames[0].shape[:2], bool)  # the blue padding (stacks/memorial/README.txt)
    for f in frames:
        pad |= (f[..., 0] == 0) & (f[..., 1] == 0) & (f[..., 2] == 255)

    curve, rep = libhdr.recover_response(frames, times)
    response = cv2.createCalibrateDebevec().process(bgr, cv_times)
    res = alternate(runs,
                    **{"libhdr.recover_response": lambda: clock(
                        lambda: libhdr.recover_response(frames, times)),
                       "cv2.createCalibrateDebevec": lambda: clock(
                        lambda: cv2.createCalibrateDebevec().process(bgr, cv_times))})
    report(f"Memorial ({len(frames)} frames {frames[0].shape[1]}x{frames[0].shape[0]}): "
           f"response recovery ({rep['samples_used']} vs OpenCV's 70 samples)", res,
           "libhdr.recover_response")
    res = alternate(runs,
                    **{"libhdr.merge (given curve)": lambda: clock(
                        lambda: libhdr.merge(frames, times, curve)),
                       "cv2.createMergeDebevec": lambda: clock(
                        lambda: cv2.createMergeDebevec().process(bgr, cv_times, response)),
                       "libhdr.merge (recover+refine)": lambda: clock(
                        lambda: libhdr.merge(frames, times))})
    report("Memorial merge", res, "libhdr.merge (given curve)")
    ours, _, info = libhdr.merge(frames, times, full_output=True)
    theirs = cv2.createMergeDebevec().process(bgr, cv_times, response)[..., ::-1]
    cv_curve = np.log(response[:, 0, ::-1].astype(np.float64))
    print("  accuracy: re-exposure RMS (code values; frames predicted from the map and its "
          "curve, codes 10-245, padding masked)")
    refined = info["refinement"]
    print(f"    libhdr (recovered, then refined: {refined['iterations']} rounds kept): "
          f"{reexposure_rms(ours, info['curve'], frames, times, ~pad):.2f}")
    print(f"    OpenCV CalibrateDebevec + MergeDebevec: "
          f"{reexposure_rms(theirs, cv_curve, frames, times, ~pad):.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="1 MP merge/tone map, 2 MP read")
    ap.add_argument("--shared-data", default=str(pathlib.Path(__file__).resolve().parents[2] /
                                                  "shared" / "data"))
    args = ap.parse_args()
    print(f"bench_python: libhdr {libhdr.__version__}, OpenCV {cv2.__version__}, NumPy "
          f"{np.__version__}, Python {sys.version.split()[0]}, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.2f}")
    mw, mh = (1200, 900) if args.quick else (4000, 3000)
    rw, rh = (1600, 1200) if args.quick else (4000, 4000)
    radiance = bench_merge(args.runs, mw, mh)
    bench_two_threads(args.runs, mw // 2, mh // 2)
    bench_tonemap(args.runs, radiance)
    with tempfile.TemporaryDirectory() as d:
        bench_read(args.runs, rw, rh, d)
    bench_memorial(max(1, args.runs // 2), pathlib.Path(args.shared_data))
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
