#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks libhdr's include graph against the layers of STYLE.md section 1.

    check_layers.py LIBHDR_DIR     check libhdr/include and libhdr/src; exit 1 on a violation
    check_layers.py --self-test    check trees with one planted violation each, expect failure

Every `#include` under LIBHDR_DIR/include/hdr and LIBHDR_DIR/src is read and checked:
  1. a module includes only itself, core and the modules its row of ALLOWED lists;
  2. OpenCV, OpenEXR, Ceres and exiv2 appear only where THIRD_PARTY allows them, which is
     never in a public header (but the opt-in hdr/io/opencv_interop.h for OpenCV);
  3. public headers include only the standard library, Eigen (mie, render: STYLE section 3)
     and other public headers ("hdr/..."), never a private *_impl.h;
  4. no cv::, Imf::, Imath::, Iex:: or ceres:: in the code of a public header.
A file outside a known module, or an include that resolves to no file of libhdr, is a
violation too, so a new module has to be added to ALLOWED (and to STYLE section 1) first.
"""

import os
import re
import sys
import tempfile

# --- The layers: a copy of STYLE.md section 1 ("Layout: one module per concern"). ----------
# Keep this table and STYLE section 1 in step; README.md's module list follows it too.
#
#   apps/ (CLIs), samples/, python/   anything below
#   pipeline   file names in, files out: stacks from paths + EXIF, probes from files, CSVs
#   plot       response and histogram plots, returned as Images
#   render     media inside shapes, probes, spectral path tracing (uses media, mie)
#   merge      merging, alignment, deghosting (uses response)
#   tonemap    response (the only Ceres user)    media (uses mie)    mie    io (OpenEXR)
#   core       Image, views, Result/Error, metadata, Rng, CIE tables (every module uses it)
#
# The modules each module may include besides itself. Modules on one row of the diagram are
# peers and never include each other; only pipeline includes io ("algorithms take images and
# values, not file names").
ALLOWED = {
    "core": set(),
    "io": {"core"},
    "mie": {"core"},
    "media": {"core", "mie"},
    "response": {"core"},
    "tonemap": {"core"},
    # refine_response (merge/refine.h) refines a response curve by merging the frames with it
    # (merge_exposures) and refitting: it lives in merge, which uses response, so the edge is
    # merge -> response and response never includes merge.
    "merge": {"core", "response"},
    "render": {"core", "media", "mie"},
    # The response plot draws a response::ResponseCurve, the histogram plot a
    # tonemap::LogHistogram and tonemap::CurvePoint.
    "plot": {"core", "response", "tonemap"},
    "pipeline": {"core", "io", "mie", "media", "response", "tonemap", "merge", "render", "plot"},
}

# --- Third-party libraries (STYLE sections 1 and 3). ---------------------------------------
# name, pattern on the included path, and the implementation files (under src/: .cpp and
# private *_impl.h, never installed) that may include it, as (module, file-name prefix or "").
THIRD_PARTY = [
    (
        "OpenCV",
        re.compile(r"^opencv2/"),
        # Codecs in io, drawing in plot, warps in merge's alignment (STYLE section 1). The Ward
        # operator's acuity pyramid (cv::resize, INTER_AREA) and veil (cv::filter2D) also use
        # it; STYLE section 1 does not list tonemap yet, so only those files are allowed.
        {("io", ""), ("plot", ""), ("merge", "align"), ("tonemap", "ward_")},
    ),
    ("OpenEXR", re.compile(r"^(OpenEXR/|Imf|Imath|Iex|IlmThread)"), {("io", "")}),
    ("Ceres", re.compile(r"^ceres/"), {("response", "")}),
    ("exiv2", re.compile(r"^exiv2/"), {("io", "")}),
]
# The opt-in inline interop header (OIIO's imagebufalgo_opencv.h pattern) may include OpenCV.
OPENCV_INTEROP_HEADER = "io/opencv_interop.h"
# Public headers may use Eigen in these modules only (it is then a PUBLIC dependency).
EIGEN_PUBLIC = {"mie", "render"}
FORBIDDEN_TOKENS = re.compile(r"\b(cv|Imf|Imath|Iex|ceres)::")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
STD_HEADER = re.compile(r"^[a-z_0-9]+(\.h)?$")  # <vector>, <cstdint>, <sys/...> excluded


def strip_comments_and_strings(text):
    """The code of a C++ file with comments and string/char literals blanked."""
    out = []
    i = 0
    n = len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


class Tree:
    """The files of one libhdr directory (include/hdr/<mod>/..., src/<mod>/...)."""

    def __init__(self, root):
        self.root = os.path.abspath(root)
        self.include = os.path.join(self.root, "include", "hdr")
        self.src = os.path.join(self.root, "src")
        self.files = []  # (path, module or None, is_public)
        for base, public in ((self.include, True), (self.src, False)):
            for dirpath, _, names in os.walk(base):
                for name in sorted(names):
                    if name.endswith((".h", ".cpp", ".inc")):
                        path = os.path.join(dirpath, name)
                        rel = os.path.relpath(path, base)
                        module = rel.split(os.sep)[0] if os.sep in rel else None
                        self.files.append((path, module, public))

    def module_of_private(self, including, target):
        """Module of a quoted non-"hdr/" include: relative to the includer, then to src/."""
        for base in (os.path.dirname(including), self.src):
            path = os.path.normpath(os.path.join(base, target))
            if os.path.isfile(path) and path.startswith(self.src + os.sep):
                rel = os.path.relpath(path, self.src)
                return rel.split(os.sep)[0] if os.sep in rel else None
        return None


def check(root):
    """Returns (violations, statistics) for the libhdr directory `root`."""
    tree = Tree(root)
    errors = []
    stats = {"files": 0, "includes": 0, "modules": set()}
    for path, module, public in tree.files:
        rel = os.path.relpath(path, tree.root)
        stats["files"] += 1
        if module not in ALLOWED:
            errors.append(f"{rel}: not in a known module (add it to ALLOWED and STYLE section 1)")
            continue
        stats["modules"].add(module)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        file_name = os.path.basename(path)
        mod_rel = os.path.relpath(path, tree.include if public else tree.src)
        for line_no, line in enumerate(text.splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            stats["includes"] += 1
            kind, target = m.groups()
            where = f"{rel}:{line_no}: #include {kind}{target}{'>' if kind == '<' else kind}"
            if target.startswith("hdr/"):
                if kind == "<":
                    errors.append(f'{where}: include libhdr headers with quotes ("hdr/...")')
                parts = target.split("/")
                dep = parts[1] if len(parts) > 2 else None
                if dep not in ALLOWED:
                    errors.append(f"{where}: not a header of a known module")
                elif not os.path.isfile(os.path.join(tree.include, *parts[1:])):
                    errors.append(f"{where}: no such public header")
                elif dep != module and dep not in ALLOWED[module]:
                    allowed = ", ".join(sorted(ALLOWED[module])) or "nothing"
                    errors.append(
                        f"{where}: {module} may include only itself and {allowed} (STYLE section 1)"
                    )
                continue
            if kind == '"':
                if public:
                    errors.append(f"{where}: a public header includes only public headers")
                    continue
                dep = tree.module_of_private(path, target)
                if dep is None:
                    errors.append(f"{where}: resolves to no file of libhdr/src")
                elif dep != module and dep not in ALLOWED[module]:
                    errors.append(f"{where}: private header of {dep}, which {module} may not use")
                continue
            # <...>: the standard library, or a third-party library with a rule.
            for name, pattern, allowed_in in THIRD_PARTY:
                if not pattern.search(target):
                    continue
                if public:
                    if not (name == "OpenCV" and mod_rel.replace(os.sep, "/") == OPENCV_INTEROP_HEADER):
                        errors.append(f"{where}: {name} in a public header (STYLE section 3)")
                elif not any(
                    module == m and file_name.startswith(prefix) for m, prefix in allowed_in
                ):
                    errors.append(f"{where}: {name} is not allowed in {module}/{file_name}")
                break
            else:
                if public and not STD_HEADER.match(target):
                    if target.startswith("Eigen/"):
                        if module not in EIGEN_PUBLIC:
                            errors.append(f"{where}: Eigen in a public header of {module}")
                    else:
                        errors.append(f"{where}: a third-party header in a public header")
        if public and mod_rel.replace(os.sep, "/") != OPENCV_INTEROP_HEADER:
            code = strip_comments_and_strings(text)
            for line_no, line in enumerate(code.splitlines(), 1):
                t = FORBIDDEN_TOKENS.search(line)
                if t:
                    errors.append(f"{rel}:{line_no}: {t.group(0)} in a public header (STYLE 3)")
    return errors, stats


# --- Self-test: a clean tree passes, and each planted violation fails. ---------------------

CLEAN = {
    "include/hdr/core/error.h": "#pragma once\n#include <string>\n/// Not a cv::Mat.\n",
    "include/hdr/io/exr.h": '#pragma once\n#include "hdr/core/error.h"\n',
    "include/hdr/response/curve.h": '#pragma once\n#include <vector>\n#include "hdr/core/error.h"\n',
    "include/hdr/merge/merge.h": '#pragma once\n#include "hdr/response/curve.h"\n',
    "include/hdr/render/probe.h": '#pragma once\n#include <Eigen/Core>\n#include "hdr/core/error.h"\n',
    "src/merge/merge.cpp": '#include "hdr/merge/merge.h"\n#include "merge/merge_impl.h"\n',
    "src/merge/merge_impl.h": '#pragma once\n#include "hdr/core/error.h"\n',
    "src/merge/align.cpp": '#include <opencv2/core.hpp>\n#include "hdr/merge/merge.h"\n',
    "src/response/solve.cpp": '#include <ceres/ceres.h>\n#include "hdr/response/curve.h"\n',
    "src/io/exr.cpp": '#include <ImfRgbaFile.h>\n#include <opencv2/imgcodecs.hpp>\n',
}

# name -> (file, content, expected fragment of the message)
PLANTED = {
    "upward include": (
        "src/response/solve2.cpp",
        '#include "hdr/merge/merge.h"\n',
        "response may include only itself and core",
    ),
    "peer include": (
        "include/hdr/tonemap/op.h",
        '#pragma once\n#include "hdr/io/exr.h"\n',
        "tonemap may include only",
    ),
    "io in an algorithm": (
        "src/render/probe.cpp",
        '#include "hdr/io/exr.h"\n',
        "render may include only",
    ),
    "OpenCV outside its modules": (
        "src/response/plot.cpp",
        "#include <opencv2/imgproc.hpp>\n",
        "OpenCV is not allowed in response/plot.cpp",
    ),
    "OpenCV in merge outside alignment": (
        "src/merge/deghost.cpp",
        "#include <opencv2/core.hpp>\n",
        "OpenCV is not allowed in merge/deghost.cpp",
    ),
    "OpenCV in a public header": (
        "include/hdr/io/image.h",
        "#pragma once\n#include <opencv2/core.hpp>\n",
        "OpenCV in a public header",
    ),
    "OpenEXR outside io": (
        "src/merge/exr.cpp",
        "#include <OpenEXR/ImfHeader.h>\n",
        "OpenEXR is not allowed in merge/exr.cpp",
    ),
    "Ceres outside response": (
        "src/merge/fit.cpp",
        "#include <ceres/ceres.h>\n",
        "Ceres is not allowed in merge/fit.cpp",
    ),
    "cv:: type in a public header": (
        "include/hdr/core/mat.h",
        "#pragma once\nvoid f(const cv::Mat& m);  // a cv::Mat\n",
        "cv:: in a public header",
    ),
    "private include from a public header": (
        "include/hdr/merge/more.h",
        '#pragma once\n#include "merge/merge_impl.h"\n',
        "a public header includes only public headers",
    ),
    "Eigen in a public header outside mie/render": (
        "include/hdr/merge/vec.h",
        "#pragma once\n#include <Eigen/Core>\n",
        "Eigen in a public header of merge",
    ),
    "unknown module": (
        "include/hdr/utils/misc.h",
        "#pragma once\n",
        "not in a known module",
    ),
    "missing header": (
        "src/merge/x.cpp",
        '#include "hdr/merge/nope.h"\n',
        "no such public header",
    ),
}


def write_tree(root, files):
    for rel, content in files.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(content)


def self_test():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        clean = os.path.join(tmp, "clean")
        write_tree(clean, CLEAN)
        errors, stats = check(clean)
        if errors or stats["includes"] < 10:
            failures.append(f"the clean tree should pass: {errors} ({stats['includes']} includes)")
        for name, (rel, content, fragment) in PLANTED.items():
            root = os.path.join(tmp, re.sub(r"\W+", "_", name))
            write_tree(root, {**CLEAN, rel: content})
            errors, _ = check(root)
            if len(errors) != 1 or fragment not in errors[0]:
                failures.append(f"{name}: expected one violation with '{fragment}', got {errors}")
    for f in failures:
        print("self-test FAILED:", f)
    print(f"self-test: {len(PLANTED)} planted violations, {len(failures)} not caught as expected")
    return 1 if failures else 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 2:
        print(__doc__)
        return 2
    errors, stats = check(argv[1])
    for e in errors:
        print(e)
    # A wrong path or an empty tree must not pass: every module of ALLOWED has files.
    missing = set(ALLOWED) - stats["modules"]
    if missing:
        print(f"no files of modules {sorted(missing)} under {argv[1]}: wrong directory?")
        return 1
    print(
        f"layers: {stats['files']} files, {stats['includes']} includes, "
        f"{len(stats['modules'])} modules, {len(errors)} violations"
    )
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
