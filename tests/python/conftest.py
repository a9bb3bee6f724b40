# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python binding tests.

CTest (tests/python/CMakeLists.txt) runs each test file with Debian's python3 -m pytest, with
PYTHONPATH at the built package (build/python) and these environment variables:
  HDR_SHARED_DATA  the shared test data (../shared/data beside the checkout)
  HDR_APPS_DIR     the built command-line tools (build/apps), for results "against the C++"
  HDR_BUILD_DIR    the build tree (packaging tests)
  HDR_SOURCE_DIR   the checkout
Tests write only below pytest's tmp_path.
"""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import libhdr

SOURCE_DIR = pathlib.Path(
    os.environ.get("HDR_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHARED_DATA = pathlib.Path(
    os.environ.get("HDR_SHARED_DATA", SOURCE_DIR.parent / "shared" / "data")).resolve()
APPS_DIR = pathlib.Path(os.environ["HDR_APPS_DIR"]) if "HDR_APPS_DIR" in os.environ else None
BUILD_DIR = pathlib.Path(os.environ["HDR_BUILD_DIR"]) if "HDR_BUILD_DIR" in os.environ else None

MEMORIAL = SHARED_DATA / "stacks" / "memorial"


@pytest.fixture(scope="session")
def shared_data():
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared test data not found at {SHARED_DATA}")
    return SHARED_DATA


def app(name):
    """Path of a built command-line tool; skips the test when the tools were not built."""
    if APPS_DIR is None:
        pytest.skip("HDR_APPS_DIR not set (run through CTest)")
    path = APPS_DIR / name
    if not path.exists():
        pytest.skip(f"{path} not built")
    return str(path)


def run_app(name, *args):
    """Runs a tool and returns its completed process; fails the test on a non-zero exit."""
    proc = subprocess.run([app(name), *map(str, args)], capture_output=True, text=True)
    assert proc.returncode == 0, f"{name} {' '.join(map(str, args))}: {proc.stderr}"
    return proc


def memorial_stack(names):
    """Paths and exposure times (s) of Memorial frames, e.g. names=("0064", "0066")."""
    times = {}
    for line in (MEMORIAL / "times.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            f, t = line.split()
            times[f] = float(t)
    paths = [MEMORIAL / f"memorial{n}.png" for n in names]
    if not all(p.exists() for p in paths):
        pytest.skip("Memorial stack not found in the shared data")
    return [str(p) for p in paths], [times[p.name] for p in paths]


def synthetic_bracket(width=96, height=64, exposures=(0.25, 1.0, 4.0), seed=3, gamma=2.2):
    """A seeded scene through a gamma response: (frames uint8 RGB, exposures, radiance).

    Radiance spans ~9 stops left to right with a +-30% texture; each frame is
    round(255 * min(1, L t)^(1/gamma)).
    """
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 1.0, width, dtype=np.float64)
    base = np.exp2(9.0 * x - 6.0)[None, :, None] * np.ones((height, 1, 3))
    radiance = base * (0.7 + 0.6 * rng.random((height, width, 3))) * np.array([1.0, 0.8, 0.6])
    frames = []
    for t in exposures:
        v = np.minimum(1.0, radiance * t) ** (1.0 / gamma)
        frames.append(np.round(255.0 * v).astype(np.uint8))
    return frames, list(exposures), radiance.astype(np.float32)


@pytest.fixture
def bracket():
    return synthetic_bracket()


def gamma_curve(gamma=2.2, levels=256):
    """The (L, 3) ln f^-1 curve of synthetic_bracket's response (z = 0 mapped to z = 0.5)."""
    z = np.maximum(np.arange(levels, dtype=np.float64), 0.5) / (levels - 1)
    g = gamma * np.log(z)
    return np.repeat(g[:, None], 3, axis=1)


__all__ = ["libhdr"]
