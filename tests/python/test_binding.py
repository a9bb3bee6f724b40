# SPDX-License-Identifier: MIT
"""The binding itself: zero-copy arrays, the GIL released during calls, no leaks over 1000
calls, exceptions, docstrings with signatures, and the type stubs."""

import ast
import gc
import importlib
import inspect
import pathlib
import re
import sys
import threading
import time

import numpy as np
import pytest

import libhdr
from conftest import gamma_curve, synthetic_bracket

T = libhdr._testing


def test_outputs_own_their_pixels_without_a_copy(shared_data):
    live = T.live_images()
    img, _ = libhdr.read(shared_data / "hdr" / "grace.hdr")
    assert not img.flags["OWNDATA"] and type(img.base).__name__ == "PyCapsule"
    assert T.live_images() == live + 1
    view = img[10:20]
    del img
    gc.collect()
    assert T.live_images() == live + 1  # the slice keeps the image alive
    assert view.shape == (10, 256, 3) and np.isfinite(view).all()
    del view
    gc.collect()
    assert T.live_images() == live


def test_inputs_are_copied_only_when_they_must_be(shared_data, tmp_path):
    img, _ = libhdr.read(shared_data / "hdr" / "grace.hdr")
    n = T.input_copies()
    libhdr.write(tmp_path / "a.exr", img)  # a libhdr image, unsliced: used in place
    libhdr.tonemap_linear(img)
    display, _ = libhdr.tonemap_ward(img)
    libhdr.write(tmp_path / "d.png", display)  # results are libhdr images too
    assert T.input_copies() == n
    libhdr.tonemap_linear(np.ascontiguousarray(img.copy()))  # plain NumPy memory: one copy
    libhdr.tonemap_linear(img[::2])  # a strided view: one copy
    libhdr.tonemap_linear(img[1:])  # another first pixel: one copy
    assert T.input_copies() == n + 3
    libhdr.write(tmp_path / "m.exr", img, {"software": "test"})  # metadata: a private copy
    assert T.input_copies() == n + 4
    assert libhdr.read(tmp_path / "m.exr")[1]["software"] == "test"
    img[0, 0] = 7.0  # in-place edits are seen: the array is the image
    libhdr.write(tmp_path / "b.exr", img, half=False)
    assert libhdr.read(tmp_path / "b.exr")[0][0, 0, 0] == 7.0


def _merge_inputs():
    frames, exposures, _ = synthetic_bracket(1600, 1000, exposures=(0.25, 1.0, 4.0))
    return frames, exposures, gamma_curve()


def _merge_in_threads(frames, exposures, curve, n, calls=1):
    """n threads each merging `calls` times (threads=1 each): wall time and, per thread and
    call, the times of its progress callbacks (made from inside the library)."""
    events = [[[] for _ in range(calls)] for _ in range(n)]

    def work(i):
        for j in range(calls):
            libhdr.merge(frames, exposures, curve, threads=1,
                         progress=lambda f: events[i][j].append(time.perf_counter()))

    ts = [threading.Thread(target=work, args=(i,)) for i in range(n)]
    t0 = time.perf_counter()
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return time.perf_counter() - t0, events


def test_gil_is_released_during_calls():
    """Two threads merge at the same time: progress of one thread's merge, reported from inside
    the library, comes while the other thread's merge is running (between that call's first
    and last report). Were the GIL held during a call, the other thread could not even enter
    the library then. And the main thread keeps running Python while another thread is inside
    a call. Holds under any load (five calls per thread give the scheduler room)."""
    frames, exposures, curve = _merge_inputs()
    _, (a, b) = _merge_in_threads(frames, exposures, curve, 2, calls=5)
    assert all(len(e) > 10 for e in a + b)

    def inside(windows, times):
        return sum(any(w[0] < t < w[-1] for w in windows) for t in times)

    both = inside(a, [t for call in b for t in call]) + inside(b, [t for call in a for t in call])
    assert both > 5, both

    done = threading.Event()
    worker = threading.Thread(target=lambda: (libhdr.merge(frames, exposures, curve, threads=1),
                                              done.set()))
    spins = 0
    worker.start()
    while not done.is_set():
        spins += 1
    worker.join()
    assert spins > 10000, spins


def _rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def test_no_leak_over_1000_calls(shared_data, tmp_path):
    """1000 calls of each kind (results and exceptions) leave the resident set, the live image
    count and the inputs' reference counts where they were (a leaked 128x256 image per call
    would be 380 MB)."""
    src = shared_data / "hdr" / "grace.hdr"
    frames, exposures, _ = synthetic_bracket(32, 24)
    curve = gamma_curve()
    small = np.random.default_rng(1).random((24, 32, 3), dtype=np.float32)
    missing = tmp_path / "missing.hdr"

    def calls():
        img, meta = libhdr.read(src)
        libhdr.tonemap_linear(img)
        libhdr.tonemap_linear(small)
        libhdr.merge(frames, exposures, curve, confidence=True, full_output=True)
        libhdr.mie.sphere(1.33, [1.0, 2.0], angles=[0, 90])
        libhdr.write(tmp_path / "o.pfm", small, meta)
        try:
            libhdr.read(missing)
        except FileNotFoundError:
            pass
        try:
            libhdr.merge(frames[:1], exposures[:1], curve)
        except ValueError:
            pass

    refs = [sys.getrefcount(x) for x in (small, frames[0], curve)]
    for _ in range(100):  # warm up allocator pools and pybind11's caches
        calls()
    gc.collect()
    rss, live = _rss_mb(), T.live_images()
    for _ in range(1000):
        calls()
    gc.collect()
    assert T.live_images() == live
    assert [sys.getrefcount(x) for x in (small, frames[0], curve)] == refs
    assert _rss_mb() - rss < 8, _rss_mb() - rss


def test_exceptions_carry_the_code_and_message():
    assert issubclass(libhdr.NotConvergedError, RuntimeError)
    with pytest.raises(ValueError) as e:
        libhdr.mie.sphere(0, 1.0)
    assert e.value.code == "invalid_argument" and str(e.value)


PUBLIC = ["read", "write", "read_codes", "exposures_from_exif", "exposure_info",
          "recover_response", "merge", "merge_files", "align", "tonemap_linear", "tonemap_ward",
          "render", "mie.sphere", "mie.sphere_physical", "media.milk", "media.water",
          "media.ice"]


def _function(name):
    obj = libhdr
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def _stub_signatures():
    """Parameter names of every function in the .pyi stubs, by dotted name (first overload)."""
    pkg = pathlib.Path(libhdr.__file__).parent
    out = {}
    for stub, prefix in (("__init__.pyi", ""), ("mie.pyi", "mie."), ("media.pyi", "media.")):
        tree = ast.parse((pkg / stub).read_text())
        for node in tree.body:
            if isinstance(node, ast.FunctionDef) and prefix + node.name not in out:
                a = node.args
                out[prefix + node.name] = ([p.arg for p in a.posonlyargs + a.args],
                                           [p.arg for p in a.kwonlyargs])
    return out


def test_docstrings_signatures_and_stubs():
    """Every function has a docstring that help() shows with a real signature, and the stubs
    (which editors read; py.typed marks the package typed) declare the same parameters."""
    pkg = pathlib.Path(libhdr.__file__).parent
    assert (pkg / "py.typed").exists()
    stubs = _stub_signatures()
    for name in PUBLIC:
        f = _function(name)
        assert f.__doc__ and len(f.__doc__) > 200, name
        sig = inspect.signature(f)
        positional = [p.name for p in sig.parameters.values()
                      if p.kind == inspect.Parameter.POSITIONAL_OR_KEYWORD]
        keyword = [p.name for p in sig.parameters.values()
                   if p.kind == inspect.Parameter.KEYWORD_ONLY]
        assert stubs[name] == (positional, keyword), name
        for p in sig.parameters.values():
            assert re.search(r"\b" + p.name + r"\b", f.__doc__), (name, p.name)
    assert "FileNotFoundError" in libhdr.__doc__ and "GIL" in libhdr.__doc__
    assert libhdr.__version__.count(".") == 2
    assert importlib.import_module("libhdr.mie").sphere is libhdr.mie.sphere  # submodules
    assert importlib.import_module("libhdr.media").milk is libhdr.media.milk
    assert set(libhdr.__all__) >= {n.split(".")[0] for n in PUBLIC}
