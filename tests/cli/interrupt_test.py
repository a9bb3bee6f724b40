#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Ctrl-C and kill leave no temporary file (issue #20).

    interrupt_test.py HDR_CONVERT HDR_MERGE STACK_TXT WORK_DIR

1. hdr-convert writes a large EXR (random floats, zip: seconds of work); as soon as its
   temporary `.out.exr.tmp-PID-N` appears, the test sends SIGINT (then, in a second run,
   SIGTERM). The tool must die by that signal (a shell shows 130 / 143: 128 + N), leave no
   temporary and no out.exr, and the input must be untouched.
2. hdr-merge is interrupted while it calibrates (its progress line says so): same checks.
Exit 0 when every check passes; otherwise a message and exit 1.
"""

import os
import signal
import subprocess
import sys
import time


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def write_random_pfm(path, width, height):
    """A PFM of finite random floats in (-2, 2): exponent bits cleared to stay finite, and
    incompressible, so zip has real work to do."""
    n = width * height * 3 * 4
    data = bytearray(os.urandom(n))
    # Little-endian floats: byte 3 holds the sign (bit 7) and the top 7 exponent bits; clearing
    # bit 6 keeps the exponent at most 127 (|v| < 2), never all ones (no inf, no NaN).
    table = bytes((b & 0x3F) | (b & 0x80) for b in range(256))
    data[3::4] = data[3::4].translate(table)
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (width, height))
        f.write(data)


def entries(work):
    return sorted(os.listdir(work))


def interrupt_convert(tool, work, sig):
    src = os.path.join(work, "big.pfm")
    before = entries(work)
    for width, height in ((2000, 1500), (3000, 2500), (4000, 3000)):
        write_random_pfm(src, width, height)
        before = entries(work)
        start = time.monotonic()
        proc = subprocess.Popen(
            [tool, "big.pfm", "out.exr", "--float", "--exr-compression", "zip"],
            cwd=work,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        caught = None
        while proc.poll() is None:
            tmps = [e for e in os.listdir(work) if e.startswith(".out.exr.tmp-")]
            if tmps:
                caught = tmps[0]
                proc.send_signal(sig)
                break
            time.sleep(0.001)
        out, err = proc.communicate(timeout=120)
        elapsed = time.monotonic() - start
        if caught is None:
            # The write finished before the poll saw its temporary: try a bigger one.
            print("note: %dx%d written in %.2f s before the temporary was seen; retrying larger"
                  % (width, height, elapsed))
            os.remove(os.path.join(work, "out.exr"))
            continue
        print("%s: sent %s when %s appeared (%dx%d, %.2f s in); exit %d"
              % (os.path.basename(tool), signal.Signals(sig).name, caught, width, height,
                 elapsed, proc.returncode))
        if proc.returncode != -sig:
            fail("expected death by %s (returncode %d), got %d; stderr: %s"
                 % (signal.Signals(sig).name, -sig, proc.returncode, err.decode()))
        after = entries(work)
        if after != before:
            fail("directory holds %s after the interrupt, expected %s" % (after, before))
        return
    fail("could not interrupt hdr-convert mid-write (every write finished first)")


def interrupt_merge(tool, stack, work):
    before = entries(work)
    proc = subprocess.Popen(
        [tool, "--stack", stack, "--samples", "4000", "-o", "merged.exr",
         "--response-out", "r.csv", "--plot", "r.png"],
        cwd=work,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    seen = b""
    while True:
        line = proc.stderr.readline()
        if not line:
            break
        seen += line
        if b"calibrating" in line:  # "hdr-merge: calibrating 25%"
            proc.send_signal(signal.SIGINT)
            break
    proc.communicate(timeout=120)
    print("hdr-merge: sent SIGINT while calibrating; exit %d" % proc.returncode)
    if proc.returncode != -signal.SIGINT:
        fail("hdr-merge: expected death by SIGINT, got %d; stderr so far: %s"
             % (proc.returncode, seen.decode()))
    after = entries(work)
    if after != before:
        fail("hdr-merge left %s, expected %s" % (after, before))


def main():
    if len(sys.argv) != 5:
        fail(__doc__)
    convert, merge, stack, work = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    for e in os.listdir(work):
        os.remove(os.path.join(work, e))
    interrupt_convert(convert, work, signal.SIGINT)
    interrupt_convert(convert, work, signal.SIGTERM)
    os.remove(os.path.join(work, "big.pfm"))
    interrupt_merge(merge, stack, work)
    print("ok")


if __name__ == "__main__":
    main()
