#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Runs the scale-out recipes of the READMEs locally, through GNU parallel (issue #15).

    scaleout_test.py merge  --tool HDR_MERGE --samples SAMPLES_DATA --work DIR
    scaleout_test.py render --tool HDR_RENDER --convert HDR_CONVERT --work DIR

merge:  a manifest of 8 stacks (subsets of the sample bracket) merged once unsharded and once
        as `parallel hdr-merge --threads 1 --manifest m.txt --shard {}/4 ::: 0 1 2 3`
        (apps/hdr-merge/README.md); every output must be byte-identical to the unsharded one
        (PFM holds only the pixels, so this is pixel equality across thread counts and
        shards). Then shard 1/4 is started alone and killed once its first output exists,
        with SIGTERM (what Slurm and parallel send) and with SIGKILL: each output that exists
        afterwards must be complete (equal to the reference), SIGTERM must leave no temporary
        file, and rerunning the four shards must complete the manifest with outputs equal to
        the reference.
render: 4 parts of 4 samples (`--first-sample $(({}*4)) --spp 4`, through parallel as in
        apps/hdr-render/README.md) combined with --combine, against one 16-sample render of
        the same seed: equal to float rounding (relative 1e-5; the combination rescales and
        re-sums the parts' means, so it is not bit-exact), and the combined file's sample
        count is 16. A part killed mid-render (SIGTERM, then SIGKILL) leaves no part file;
        rerunning its command gives the same part, byte for byte.
Exit status 0 when every check holds; each failure is printed.
"""

import argparse
import array
import os
import shutil
import signal
import subprocess
import sys
import time

FAILURES = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        FAILURES.append(what)
    return cond


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        print("$", " ".join(cmd), "->", r.returncode, "\n", r.stdout, r.stderr)
    return r


def parallel(args, cwd):
    # --will-cite: GNU parallel's citation notice; --halt: a failing job fails the run.
    return run(["parallel", "--will-cite", "--halt", "now,fail=1", "-j", "2"] + args, cwd=cwd)


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    kind, dims, scale, pixels = data.split(b"\n", 3)
    w, h = map(int, dims.split())
    channels = 3 if kind == b"PF" else 1
    values = array.array("f")
    values.frombytes(pixels[: w * h * channels * 4])
    if float(scale) > 0:  # big-endian
        values.byteswap()
    return (w, h, channels), values


def leftovers(directory, expected):
    """Files in `directory` that are not among the expected output names."""
    return sorted(n for n in os.listdir(directory) if n not in expected)


def kill_when(proc, ready, sig, timeout=60.0):
    """Sends `sig` to proc as soon as ready() holds; returns True if proc was still running."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None and not ready():
        time.sleep(0.002)
    alive = proc.poll() is None
    if alive:
        proc.send_signal(sig)
    proc.wait()
    return alive


# --- merge -------------------------------------------------------------------------------------

def merge_case(a):
    work = a.work
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, "stacks"))
    frames = [f"bracket_{i}.jpg" for i in range(6)]
    seconds = ["1/1024", "1/256", "1/64", "1/16", "1/4", "1/1"]
    # 8 stacks: every window of 4 to 6 consecutive frames (3 + 2 + 1), and the even and odd
    # frames (two stops apart).
    subsets = [list(range(s, s + n)) for n in (4, 5, 6) for s in range(0, 7 - n)]
    subsets += [[0, 2, 4], [1, 3, 5]]
    names = []
    for k, subset in enumerate(subsets):
        name = f"s{k:02d}.txt"
        with open(os.path.join(work, "stacks", name), "w") as f:
            for i in subset:
                f.write(f"{os.path.join(a.samples, frames[i])} {seconds[i]}\n")
        names.append(name)

    def manifest(out_dir):
        path = os.path.join(work, f"{out_dir}.txt")
        with open(path, "w") as f:
            f.write("# OUTPUT INPUT\n")
            for k, name in enumerate(names):
                f.write(f"{out_dir}/{k:04d}.pfm stacks/{name}\n")
        return path

    outputs = [f"{k:04d}.pfm" for k in range(len(names))]
    ref = run([a.tool, "-q", "--manifest", manifest("ref")], cwd=work)
    if not check(ref.returncode == 0, "unsharded manifest run exits 0"):
        return

    def same_as_ref(out_dir, name):
        with open(os.path.join(work, out_dir, name), "rb") as f1, \
                open(os.path.join(work, "ref", name), "rb") as f2:
            return f1.read() == f2.read()

    # 4 shards through GNU parallel, one thread each (the README's command, locally).
    m = manifest("sharded")
    r = parallel([a.tool, "--quiet", "--threads", "1", "--manifest", m, "--shard", "{}/4",
                  ":::", "0", "1", "2", "3"], cwd=work)
    check(r.returncode == 0, "parallel over 4 shards exits 0")
    have = [n for n in outputs if os.path.exists(os.path.join(work, "sharded", n))]
    check(have == outputs, f"4 shards wrote all {len(outputs)} outputs (got {len(have)})")
    check(all(same_as_ref("sharded", n) for n in have),
          "every sharded output is byte-identical to the unsharded run")
    check(leftovers(os.path.join(work, "sharded"), outputs) == [],
          "no other file in the sharded output directory")

    # A shard killed mid-run. Shard 1/4 holds stacks 1 and 5; kill when stack 1 is written.
    for sig in (signal.SIGTERM, signal.SIGKILL):
        m = manifest("killed")
        shutil.rmtree(os.path.join(work, "killed"), ignore_errors=True)
        proc = subprocess.Popen([a.tool, "--quiet", "--threads", "1", "--manifest", m,
                                 "--shard", "1/4"], cwd=work,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        first = os.path.join(work, "killed", outputs[1])
        alive = kill_when(proc, lambda: os.path.exists(first), sig)
        signame = signal.Signals(sig).name
        if not check(alive, f"{signame}: shard 1/4 was still running after its first output"):
            continue
        out_dir = os.path.join(work, "killed")
        written = [n for n in outputs if os.path.exists(os.path.join(out_dir, n))]
        check(outputs[1] in written and len(written) < 2,
              f"{signame}: the shard stopped part-way ({len(written)} of its 2 outputs)")
        check(all(same_as_ref("killed", n) for n in written),
              f"{signame}: every output that exists is complete (equal to the reference)")
        extra = leftovers(out_dir, outputs)
        if sig == signal.SIGTERM:
            check(extra == [], f"{signame}: no temporary file left ({extra})")
        else:
            # SIGKILL cannot be handled: the temporary (.NAME.tmp-PID-N) may stay, but never
            # under an output's name.
            check(all(n.startswith(".") and ".tmp-" in n for n in extra),
                  f"{signame}: nothing but hidden temporaries beside the outputs ({extra})")
            print(f"      SIGKILL left {len(extra)} temporary file(s): {extra}")
        r = parallel([a.tool, "--quiet", "--threads", "1", "--manifest", m, "--shard", "{}/4",
                      ":::", "0", "1", "2", "3"], cwd=work)
        check(r.returncode == 0, f"{signame}: rerunning the 4 shards exits 0")
        have = [n for n in outputs if os.path.exists(os.path.join(out_dir, n))]
        check(have == outputs and all(same_as_ref("killed", n) for n in have),
              f"{signame}: the rerun completed the manifest, every output equal to the reference")


# --- render ------------------------------------------------------------------------------------

RENDER = ["--scene", "milk-glass", "--size", "64x48", "--seed", "7", "-q", "--threads", "1"]


def render_case(a):
    work = a.work
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    r = run([a.tool] + RENDER + ["--spp", "16", "-o", "full.exr"], cwd=work)
    if not check(r.returncode == 0, "the 16-sample render exits 0"):
        return
    # The README's split through parallel: the shell expands $(({}*4)).
    r = parallel([a.tool] + RENDER + ["--first-sample", "$(({}*4))", "--spp", "4",
                                      "-o", "part_{}.exr", ":::", "0", "1", "2", "3"],
                 cwd=work)
    check(r.returncode == 0, "parallel over 4 render parts exits 0")
    parts = [f"part_{i}.exr" for i in range(4)]
    if not check(all(os.path.exists(os.path.join(work, p)) for p in parts), "4 parts written"):
        return

    def combine_and_compare(label):
        out = f"combined_{label}.exr"
        r = run([a.tool, "-q", "--combine"] + parts + ["-o", out], cwd=work)
        if not check(r.returncode == 0, f"{label}: --combine exits 0"):
            return
        for name in ("full", f"combined_{label}"):
            run([a.convert, "-q", f"{name}.exr", f"{name}.pfm"], cwd=work)
        (shape_a, full), (shape_b, comb) = (read_pfm(os.path.join(work, "full.pfm")),
                                            read_pfm(os.path.join(work, f"combined_{label}.pfm")))
        check(shape_a == shape_b, f"{label}: combined image has the render's shape")
        worst = max(abs(x - y) / max(abs(x), 1e-30) for x, y in zip(full, comb))
        differ = sum(1 for x, y in zip(full, comb) if x != y)
        print(f"      combined vs 16-sample render: {differ} of {len(full)} values differ, "
              f"largest relative difference {worst:.2e}")
        check(worst <= 1e-5, f"{label}: combined parts equal the single render to float "
                             f"rounding (relative {worst:.1e} <= 1e-5)")
        info = run([a.convert, "--info", out], cwd=work)
        text = info.stdout + info.stderr
        check("sample_count = 16\n" in text and "RENDER_SAMPLES=7:0+4,7:4+4,7:8+4,7:12+4" in text,
              f"{label}: the combined file records 16 samples and its parts' ranges")

    combine_and_compare("parallel")

    with open(os.path.join(work, parts[2]), "rb") as f:
        part2 = f.read()
    for sig in (signal.SIGTERM, signal.SIGKILL):
        signame = signal.Signals(sig).name
        os.remove(os.path.join(work, parts[2]))
        before = set(os.listdir(work))
        cmd = [a.tool] + RENDER + ["--first-sample", "8", "--spp", "4", "-o", parts[2]]
        proc = subprocess.Popen(cmd, cwd=work, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        start = time.monotonic()
        alive = kill_when(proc, lambda: time.monotonic() - start > 0.3, sig)
        if not check(alive, f"{signame}: the part was still rendering when killed"):
            continue
        check(not os.path.exists(os.path.join(work, parts[2])),
              f"{signame}: a killed part leaves no part file")
        extra = sorted(set(os.listdir(work)) - before)
        check(all(n.startswith(".") and ".tmp-" in n for n in extra) and
              (sig == signal.SIGKILL or not extra),
              f"{signame}: no other file left ({extra})")
        r = run(cmd, cwd=work)
        with open(os.path.join(work, parts[2]), "rb") as f:
            again = f.read()
        check(r.returncode == 0 and again == part2,
              f"{signame}: rerunning the part's command gives the same file, byte for byte")
    combine_and_compare("rerun")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=["merge", "render"])
    p.add_argument("--tool", required=True)
    p.add_argument("--samples")
    p.add_argument("--convert")
    p.add_argument("--work", required=True)
    a = p.parse_args()
    if shutil.which("parallel") is None:
        print("FAIL  GNU parallel is not installed (scripts/setup installs it)")
        return 1
    (merge_case if a.case == "merge" else render_case)(a)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
