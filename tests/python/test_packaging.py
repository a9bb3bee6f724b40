# SPDX-License-Identifier: MIT
"""Installing the package: `cmake --install` (component python) and `pip install
--no-build-isolation .` through the in-tree PEP 517 backend (python/build_backend.py), each
imported by a fresh interpreter from where it was installed; the sdist's contents."""

import importlib.util
import os
import pathlib
import re
import subprocess
import sys
import tarfile

import pytest

import libhdr
from conftest import BUILD_DIR, SHARED_DATA, SOURCE_DIR

CHECK = ("import libhdr, sys; img, _ = libhdr.read(sys.argv[1]); "
         "print(libhdr.__file__); print(img.shape)")


def fresh_import(path, tmp_path):
    """Imports libhdr in a new interpreter with only `path` added (no build tree)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(path)
    out = subprocess.run([sys.executable, "-c", CHECK, str(SHARED_DATA / "hdr" / "grace.hdr")],
                         capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    where, shape = out.stdout.split("\n")[:2]
    assert pathlib.Path(where).resolve().is_relative_to(pathlib.Path(path).resolve()), where
    assert shape == "(128, 256, 3)"


def need_build_dir():
    if BUILD_DIR is None or not (BUILD_DIR / "CMakeCache.txt").exists():
        pytest.skip("HDR_BUILD_DIR not set (run through CTest)")
    return BUILD_DIR


def test_cmake_install(tmp_path, shared_data):
    build = need_build_dir()
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(build), "--component", "python", "--prefix",
                    str(prefix)], check=True, capture_output=True)
    cache = (build / "CMakeCache.txt").read_text()
    rel = re.search(r"^HDR_PYTHON_INSTALL_DIR:STRING=(.*)$", cache, re.M).group(1)
    site = prefix / rel
    files = sorted(p.name for p in (site / "libhdr").iterdir())
    assert {"__init__.py", "__init__.pyi", "mie.pyi", "media.pyi", "py.typed"} <= set(files)
    assert any(f.startswith("_libhdr") and f.endswith(".so") for f in files)
    fresh_import(site, tmp_path)


def test_pip_install_no_build_isolation(tmp_path, shared_data):
    """pip drives the backend, which builds the module target in the given build tree (up to
    date here, so nothing recompiles) and zips the wheel; --target installs it."""
    build = need_build_dir()
    target = tmp_path / "target"
    env = dict(os.environ, PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    out = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation",
                          "--no-cache-dir", "--no-deps", "--target", str(target),
                          "--config-settings",
                          f"build-dir={build}",
                          str(SOURCE_DIR)], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stdout + out.stderr
    fresh_import(target, tmp_path)
    info = next(target.glob("libhdr-*.dist-info"))
    record = (info / "RECORD").read_text()
    assert "libhdr/__init__.py,sha256=" in record and "libhdr/py.typed" in record
    assert (info / "METADATA").read_text().count(f"Version: {libhdr.__version__}") == 1


def _backend():
    spec = importlib.util.spec_from_file_location("build_backend",
                                                  SOURCE_DIR / "python" / "build_backend.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_backend_refuses_a_tree_without_the_module(tmp_path):
    tree = tmp_path / "tree"
    tree.mkdir()
    (tree / "CMakeCache.txt").write_text("HDR_BUILD_PYTHON:BOOL=OFF\n")
    with pytest.raises(RuntimeError, match="HDR_BUILD_PYTHON=ON"):
        _backend().build_wheel(str(tmp_path), {"build-dir": str(tree)})
    (tree / "CMakeCache.txt").write_text(
        "HDR_BUILD_PYTHON:BOOL=ON\nPython3_EXECUTABLE:FILEPATH=/nonexistent/python\n")
    with pytest.raises(RuntimeError, match="not for"):
        _backend().build_wheel(str(tmp_path), {"build-dir": str(tree)})


def test_sdist_and_metadata(tmp_path):
    backend = _backend()
    assert backend.get_requires_for_build_wheel() == []
    name = backend.build_sdist(str(tmp_path))
    with tarfile.open(tmp_path / name) as tar:
        names = tar.getnames()
    base = name[: -len(".tar.gz")]
    for must in ("pyproject.toml", "PKG-INFO", "python/build_backend.py", "python/src/module.cpp",
                 "python/libhdr/__init__.py", "libhdr/include/hdr/core/image.h"):
        assert f"{base}/{must}" in names, must
    assert not any("/build/" in n or n.endswith(".so") for n in names)
    info = backend.prepare_metadata_for_build_wheel(str(tmp_path))
    meta = (tmp_path / info / "METADATA").read_text()
    assert f"Version: {libhdr.__version__}\n" in meta and "Requires-Dist: numpy" in meta
