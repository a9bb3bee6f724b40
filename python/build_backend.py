# SPDX-License-Identifier: MIT
"""A tiny PEP 517 build backend for libhdr's Python package (pyproject.toml points here).

It drives the project's own CMake build with the interpreter that runs it, so it needs nothing
beyond Debian's python3 packages (no scikit-build, no downloads), and zips the wheel itself:

    python3 -m pip install --no-build-isolation .                 # builds in ./build-python
    python3 -m pip install --no-build-isolation --no-deps --target DIR .
    python3 -m pip wheel --no-build-isolation -C build-dir=build . # reuse a configured tree

Config settings (pip -C KEY=VALUE):
  build-dir  a CMake build tree. An existing, configured one is used as it is, but it must have
             HDR_BUILD_PYTHON=ON for this interpreter; otherwise (default <source>/build-python)
             it is configured with only the library and the module (no tests, tools, samples).
  jobs       parallel build jobs (default: the number of CPUs).

The wheel holds the package directory the build tree assembles (build/python/libhdr: the
extension beside __init__.py, the .pyi stubs and py.typed) and a .dist-info; it is tagged for
this interpreter and platform (it links the system's OpenCV, OpenEXR, Ceres, TBB and exiv2).
"""

import base64
import hashlib
import io
import os
import pathlib
import re
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import zipfile

SOURCE = pathlib.Path(__file__).resolve().parent.parent


# --- Metadata -------------------------------------------------------------------------------

def _project():
    """The [project] table of pyproject.toml (tomllib on 3.11+, a minimal reader before)."""
    text = (SOURCE / "pyproject.toml").read_text()
    try:
        import tomllib
        return tomllib.loads(text)["project"]
    except ImportError:  # Python < 3.11: the few flat keys used below
        table = text.split("[project]", 1)[1].split("\n[", 1)[0]
        out = {}
        for key, value in re.findall(r'^(\w[\w-]*)\s*=\s*(.+)$', table, re.M):
            value = value.strip()
            out[key] = re.findall(r'"([^"]*)"', value) if value.startswith("[") else value.strip('"')
        return out


def _dist_name(project):
    return re.sub(r"[-_.]+", "_", project["name"]).lower()


def _metadata(project):
    lines = [
        "Metadata-Version: 2.1",
        f"Name: {project['name']}",
        f"Version: {project['version']}",
        f"Summary: {project.get('description', '')}",
    ]
    if "requires-python" in project:
        lines.append(f"Requires-Python: {project['requires-python']}")
    for dep in project.get("dependencies", []):
        lines.append(f"Requires-Dist: {dep}")
    lic = project.get("license")
    if isinstance(lic, dict) and "text" in lic:
        lines.append(f"License: {lic['text']}")
    return "\n".join(lines) + "\n"


def _tag():
    py = f"cp{sys.version_info.major}{sys.version_info.minor}"
    platform = re.sub(r"[-.]", "_", sysconfig.get_platform())
    return f"{py}-{py}{sys.abiflags}-{platform}"


def _dist_info(project):
    return f"{_dist_name(project)}-{project['version']}.dist-info"


# --- Building -------------------------------------------------------------------------------

def _cache_value(cache, key):
    m = re.search(rf"^{re.escape(key)}:[A-Z]+=(.*)$", cache, re.M)
    return m.group(1) if m else None


def _same_file(a, b):
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _build(config_settings):
    settings = config_settings or {}
    build_dir = pathlib.Path(settings.get("build-dir") or SOURCE / "build-python").resolve()
    jobs = str(settings.get("jobs") or os.cpu_count() or 1)
    env = dict(os.environ, CCACHE_BASEDIR=str(SOURCE))
    cache_file = build_dir / "CMakeCache.txt"
    if "build-dir" in settings and cache_file.exists():
        cache = cache_file.read_text()
        python = _cache_value(cache, "Python3_EXECUTABLE") or ""
        if _cache_value(cache, "HDR_BUILD_PYTHON") not in ("ON", "TRUE", "1"):
            raise RuntimeError(f"{build_dir} was configured without -DHDR_BUILD_PYTHON=ON")
        if not _same_file(python, sys.executable):
            raise RuntimeError(f"{build_dir} builds the module for {python}, not for "
                               f"{sys.executable}; configure it with "
                               f"-DPython3_EXECUTABLE={sys.executable}")
    else:
        cmd = ["cmake", "-S", str(SOURCE), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
               "-DHDR_BUILD_PYTHON=ON", "-DHDR_BUILD_TESTS=OFF", "-DHDR_BUILD_APPS=OFF",
               "-DHDR_BUILD_SAMPLES=OFF", "-DHDR_BUILD_BENCH=OFF",
               f"-DPython3_EXECUTABLE={sys.executable}"]
        if shutil.which("ninja") and not cache_file.exists():
            cmd += ["-G", "Ninja"]
        if shutil.which("ccache"):
            cmd += ["-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"]
        subprocess.run(cmd, check=True, env=env, stdout=sys.stderr)
    subprocess.run(["cmake", "--build", str(build_dir), "--target", "hdr_python", "--parallel",
                    jobs], check=True, env=env, stdout=sys.stderr)
    package = build_dir / "python" / "libhdr"
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    extensions = list(package.glob("_libhdr*" + suffix))
    if len(extensions) != 1:
        raise RuntimeError(f"expected one _libhdr*{suffix} in {package}, found {extensions}")
    return package


def _record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


# --- PEP 517 hooks --------------------------------------------------------------------------

def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    project = _project()
    info = pathlib.Path(metadata_directory) / _dist_info(project)
    info.mkdir(parents=True, exist_ok=True)
    (info / "METADATA").write_text(_metadata(project))
    return info.name


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    project = _project()
    package = _build(config_settings)
    info = _dist_info(project)
    name = f"{_dist_name(project)}-{project['version']}-{_tag()}.whl"
    files = {}
    for f in sorted(package.iterdir()):
        if f.is_file() and (f.suffix in (".py", ".pyi", ".so") or f.name == "py.typed"):
            files[f"libhdr/{f.name}"] = f.read_bytes()
    files[f"{info}/METADATA"] = _metadata(project).encode()
    files[f"{info}/WHEEL"] = ("Wheel-Version: 1.0\nGenerator: libhdr build_backend\n"
                              f"Root-Is-Purelib: false\nTag: {_tag()}\n").encode()
    files[f"{info}/top_level.txt"] = b"libhdr\n"
    record = [_record_line(n, d) for n, d in files.items()] + [f"{info}/RECORD,,"]
    files[f"{info}/RECORD"] = ("\n".join(record) + "\n").encode()
    path = pathlib.Path(wheel_directory) / name
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for n, d in files.items():
            zi = zipfile.ZipInfo(n, date_time=(2020, 1, 1, 0, 0, 0))
            zi.external_attr = (0o755 if n.endswith(".so") else 0o644) << 16
            zi.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(zi, d)
    return name


def _source_files():
    """The checkout's tracked files (git), else every file but build trees and outputs."""
    try:
        out = subprocess.run(["git", "-C", str(SOURCE), "ls-files", "-z"], check=True,
                             capture_output=True).stdout
        return [SOURCE / p for p in out.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        skip = re.compile(r"^(\.git|build[^/]*|out)(/|$)|__pycache__")
        return [p for p in SOURCE.rglob("*")
                if p.is_file() and not skip.search(p.relative_to(SOURCE).as_posix())]


def build_sdist(sdist_directory, config_settings=None):
    project = _project()
    base = f"{_dist_name(project)}-{project['version']}"
    path = pathlib.Path(sdist_directory) / f"{base}.tar.gz"
    with tarfile.open(path, "w:gz", format=tarfile.PAX_FORMAT) as tar:
        for f in _source_files():
            if f.is_file():
                tar.add(f, arcname=f"{base}/{f.relative_to(SOURCE).as_posix()}", recursive=False)
        pkg_info = _metadata(project).encode()
        ti = tarfile.TarInfo(f"{base}/PKG-INFO")
        ti.size = len(pkg_info)
        tar.addfile(ti, io.BytesIO(pkg_info))
    return path.name
