# SPDX-License-Identifier: MIT
"""libhdr.render: the hdr-render tool's images (same seed, same floats), probes from arrays and
files, the media dicts, progress, Ctrl-C, and errors."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import libhdr
from conftest import run_app

HG = dict(sigma_s_per_mm=1.0, sigma_a_per_mm=0.01, g=0.8)


def test_grey_medium_equals_the_cpp_tool(tmp_path):
    run_app("hdr-render", "-q", "--scene", "sphere", "--medium", "hg", "--sigma-s", 1.0,
            "--sigma-a", 0.01, "--g", 0.8, "--spp", 2, "--size", "24x16", "--seed", 3, "-o",
            tmp_path / "cli.exr")
    cli, meta = libhdr.read(tmp_path / "cli.exr")
    img, report = libhdr.render(scene="sphere", medium=HG, spp=2, size=(24, 16), seed=3,
                                full_output=True)
    assert img.shape == (16, 24, 3) and img.dtype == np.float32
    assert np.array_equal(img, cli)
    assert report["paths"] == 2 * 24 * 16 and report["ior"] == pytest.approx(1.33)
    assert report["metadata"]["sample_count"] == "2" == meta["sample_count"]


def test_named_medium_equals_the_cpp_tool(tmp_path):
    run_app("hdr-render", "-q", "--scene", "box", "--medium", "water", "--spp", 1, "--size",
            "16x12", "-o", tmp_path / "cli.exr")
    cli, _ = libhdr.read(tmp_path / "cli.exr")
    img = libhdr.render(scene="box", medium="water", spp=1, size=(16, 12))
    assert np.array_equal(img, cli)


def test_glass_wall_equals_the_cpp_tool(tmp_path):
    """glass_wall/glass_base/glass_ior render what hdr-render --glass-wall/--glass-base/
    --glass-ior does (same floats); the wall changes the image; the values are checked."""
    run_app("hdr-render", "-q", "--scene", "milk-glass", "--medium", "hg", "--sigma-s", 1.0,
            "--sigma-a", 0.01, "--g", 0.8, "--spp", 1, "--size", "12x12", "--glass-wall", 2.5,
            "--glass-base", 5, "--glass-ior", 1.52, "-o", tmp_path / "cli.exr")
    cli, _ = libhdr.read(tmp_path / "cli.exr")
    img = libhdr.render(scene="milk-glass", medium=HG, spp=1, size=(12, 12), glass_wall=2.5,
                        glass_base=5, glass_ior=1.52)
    assert np.array_equal(img, cli)
    bare = libhdr.render(scene="milk-glass", medium=HG, spp=1, size=(12, 12))
    other_ior = libhdr.render(scene="milk-glass", medium=HG, spp=1, size=(12, 12),
                              glass_wall=2.5, glass_base=5)
    assert not np.array_equal(img, bare) and not np.array_equal(img, other_ior)
    with pytest.raises(ValueError, match="only with glass_wall"):
        libhdr.render(scene="milk-glass", medium=HG, spp=1, size=(8, 8), glass_ior=1.6)
    with pytest.raises(ValueError, match="cylinder"):
        libhdr.render(scene="sphere", medium=HG, spp=1, size=(8, 8), glass_wall=2)
    with pytest.raises(ValueError, match="must be > 0"):
        libhdr.render(scene="box", medium=HG, spp=1, size=(8, 8), glass_wall=-1)


def test_media_dict_and_probes(shared_data, tmp_path):
    """A libhdr.media dict with Mie tables renders like the named medium (same model, same
    tables); a probe given as an array renders like the same probe read from its file."""
    water = libhdr.media.water(phase_tables=True)
    a = libhdr.render(scene="box", medium=water, spp=1, size=(16, 12))
    b = libhdr.render(scene="box", medium="water", spp=1, size=(16, 12))
    assert np.array_equal(a, b)
    probe_path = shared_data / "hdr" / "uffizi.hdr"  # 2:1 lat-long
    probe, _ = libhdr.read(probe_path)
    c = libhdr.render(scene="sphere", medium=HG, spp=1, size=(12, 12), probe=probe)
    d = libhdr.render(scene="sphere", medium=HG, spp=1, size=(12, 12), probe=probe_path)
    e = libhdr.render(scene="sphere", medium=HG, spp=1, size=(12, 12), probe=probe,
                      probe_scale=2.0)
    assert np.array_equal(c, d)
    assert np.mean(e) == pytest.approx(2 * np.mean(c), rel=1e-5)


def test_split_renders_combine():
    """Sample ranges [0, 2) and [2, 4) average to the 4-sample image (renderer.h)."""
    full = libhdr.render(scene="sphere", medium=HG, spp=4, size=(10, 8))
    p0 = libhdr.render(scene="sphere", medium=HG, spp=2, size=(10, 8))
    p1 = libhdr.render(scene="sphere", medium=HG, spp=2, size=(10, 8), first_sample=2)
    assert np.allclose((p0 + p1) / 2, full, rtol=1e-5, atol=1e-7)


def test_progress_and_errors(tmp_path):
    seen = []
    libhdr.render(scene="sphere", medium=HG, spp=1, size=(8, 8), progress=seen.append)
    assert seen and seen[-1] == 1.0

    class Stop(Exception):
        pass

    def stop(_):
        raise Stop()

    with pytest.raises(Stop):
        libhdr.render(scene="sphere", medium=HG, spp=1, size=(64, 64), progress=stop)
    with pytest.raises(ValueError, match="milk-glass"):
        libhdr.render(scene="teapot")
    with pytest.raises(ValueError, match="milk, water, ice"):
        libhdr.render(medium="juice")
    with pytest.raises(ValueError, match="phase applies to a named medium"):
        libhdr.render(medium=HG, phase="hg")
    with pytest.raises(ValueError, match="spp|samples"):
        libhdr.render(medium=HG, spp=0)
    with pytest.raises(FileNotFoundError):
        libhdr.render(medium=HG, probe=tmp_path / "none.hdr")
    with pytest.raises(ValueError, match="probe"):
        libhdr.render(medium=HG, probe=np.ones((10, 30, 3), np.float32))  # neither 1:1 nor 2:1


CTRL_C = textwrap.dedent("""
    import sys, time, numpy as np, libhdr
    which = sys.argv[1]
    print("ready", flush=True)
    t0 = time.monotonic()
    try:
        if which == "render":
            # ~70 million short paths: minutes of work, cancel polled every few ms
            libhdr.render(scene="sphere", medium=dict(sigma_s_per_mm=0.05, sigma_a_per_mm=0.01,
                          g=0.0), spp=64, size=(1024, 1024))
        else:
            img = np.random.default_rng(0).random((3000, 3000, 3), dtype=np.float32)
            for _ in range(100):
                libhdr.tonemap_ward(img, human=True)
    except KeyboardInterrupt:
        print("interrupted after %.2f s" % (time.monotonic() - t0), flush=True)
        sys.exit(0)
    sys.exit(1)
""")


@pytest.mark.parametrize("which", ["render", "tonemap"])
def test_ctrl_c(which):
    """SIGINT during a long call: render() stops within a row of tiles; a call that cannot be
    cancelled (tonemap_ward) raises KeyboardInterrupt as it returns. Either way the process
    gets KeyboardInterrupt, not a hang or a crash."""
    proc = subprocess.Popen([sys.executable, "-c", CTRL_C, which], stdout=subprocess.PIPE,
                            text=True, env=os.environ.copy())
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.5)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=120)
    latency = time.monotonic() - sent
    assert proc.returncode == 0 and "interrupted" in out, out
    if which == "render":
        assert latency < 5, latency  # measured 0.12 s; the whole render takes minutes
