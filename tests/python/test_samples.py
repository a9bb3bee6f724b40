# SPDX-License-Identifier: MIT
"""samples/python: each sample runs as a user would run it, and its output is checked."""

import importlib.util
import os
import subprocess
import sys

import numpy as np

import libhdr
from conftest import SOURCE_DIR

SAMPLES = SOURCE_DIR / "samples" / "python"


def run(args, **kw):
    out = subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True,
                         env=os.environ.copy(), **kw)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def test_merge_and_tonemap_sample(tmp_path):
    """The ten-line sample on the bundled bracket (samples/data): its map follows the scene the
    bracket was rendered from (samples/data/scene.hdr, ~24 stops) where the bracket sees it."""
    data = SOURCE_DIR / "samples" / "data"
    text = (SAMPLES / "merge_and_tonemap.py").read_text().split('"""')[2]  # after the docstring
    code = [l for l in text.splitlines() if l.strip() and not l.startswith(("import", "from"))]
    assert len(code) <= 11, code  # ten lines (one statement wrapped)
    out = run([SAMPLES / "merge_and_tonemap.py", data, tmp_path])
    assert "480x320" in out
    radiance, _ = libhdr.read(tmp_path / "scene.exr")
    display, _ = libhdr.read(tmp_path / "scene.png")
    assert display.shape == radiance.shape and 0 <= display.min() and display.max() <= 1
    truth, _ = libhdr.read(data / "scene.hdr")
    # Relative radiance: compare logs after removing the unknown scale, where the middle of the
    # bracket's range lies (the generator: X = 4 t L, t = 1/1024 .. 1 s).
    lum = truth.mean(axis=2)
    ok = (lum > 0.05) & (lum < 50)
    lr = np.log(radiance.mean(axis=2)[ok] / lum[ok])
    lr -= np.median(lr)
    assert np.sqrt(np.mean(lr**2)) < 0.15


def test_mie_sweep_sample_with_and_without_matplotlib(tmp_path):
    out = run([SAMPLES / "mie_sweep.py", tmp_path / "a"])
    q = float(out.split("Q_ext = ")[-1].split()[0])
    assert abs(q - 2.0) < 0.15  # the extinction paradox at x = 50
    if importlib.util.find_spec("matplotlib") is not None:
        assert (tmp_path / "a" / "mie_sweep.png").stat().st_size > 10000
    else:
        assert "plot skipped" in out
    # Without matplotlib (an import that fails) the sample skips the plot and still succeeds.
    hide = ("import runpy, sys; sys.modules['matplotlib'] = None; "
            f"sys.argv = ['mie_sweep.py', {str(tmp_path / 'b')!r}]; "
            f"runpy.run_path({str(SAMPLES / 'mie_sweep.py')!r}, run_name='__main__')")
    out = run(["-c", hide])
    assert "plot skipped" in out and not (tmp_path / "b" / "mie_sweep.png").exists()
