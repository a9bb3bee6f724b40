#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks `mie-props --medium milk --export pbrt-v4|mitsuba3 FILE` end to end: the written files
parse (a small tokenizer of pbrt-v4's scene syntax; xml.etree for Mitsuba 3), and their values
agree with the library's OpticalProperties printed by the same run (--json, 6 significant
digits): sigma_a kept, the reduced scattering sigma_s (1 - g) kept at every wavelength with the
file's own phase function (pbrt-v4's g; the mean cosine of Mitsuba's tabphase table computed
here from its values, as Mitsuba interpolates them), spectra padded to 360-830 nm. Then the
flags that do not apply are refused (exit 1) and a file that cannot be written exits 2, with no
output left behind.

usage: export_check.py MIE_PROPS WORK_DIR
"""
import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

GRID = ["--first-nm", "450", "--last-nm", "650", "--step-nm", "100"]
failures = []
checks = [0]


def check(cond, what):
    checks[0] += 1
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def close(a, b, rel, what):
    check(abs(a - b) <= rel * max(abs(a), abs(b)), f"{what}: {a} vs {b} (rel {rel})")


def run(exe, args):
    return subprocess.run([exe] + args, capture_output=True, text=True)


def pbrt_tokens(text):
    text = re.sub(r"#[^\n]*", "", text)
    return re.findall(r'"[^"]*"|\[|\]|[^\s\[\]"]+', text)


def parse_pbrt(text):
    """MakeNamedMedium "name" followed by "type key" [values] pairs."""
    tok = pbrt_tokens(text)
    check(tok[0] == "MakeNamedMedium", "pbrt: first directive is MakeNamedMedium")
    name = tok[1].strip('"')
    params, i = {}, 2
    while i < len(tok):
        decl = tok[i].strip('"').split()
        check(len(decl) == 2, f"pbrt: parameter declaration '{tok[i]}'")
        check(tok[i + 1] == "[", f"pbrt: '[' after {tok[i]}")
        j = tok.index("]", i + 2)
        vals = [v.strip('"') for v in tok[i + 2 : j]]
        if decl[0] in ("float", "spectrum"):
            vals = [float(v) for v in vals]
        params[decl[1]] = (decl[0], vals)
        i = j + 1
    return name, params


def pairs(values):
    return list(zip(values[0::2], values[1::2]))


def check_padded(spec, lam, ref, what):
    check(spec[0][0] == 360 and spec[-1][0] == 830, f"{what}: end points 360/830 nm")
    close(spec[0][1], spec[1][1], 1e-12, f"{what}: 360 nm holds the first value")
    close(spec[-1][1], spec[-2][1], 1e-12, f"{what}: 830 nm holds the last value")
    inner = spec[1:-1]
    check([p[0] for p in inner] == lam, f"{what}: grid wavelengths {lam}")
    return [p[1] for p in inner]


def table_mass_and_mean(values):
    """2 pi int p dmu and <mu> of a piecewise-linear table on the regular grid [-1, 1]."""
    n = len(values)
    h = 2.0 / (n - 1)
    mass = mean = 0.0
    for i in range(n - 1):
        a, pa, pb = -1 + i * h, values[i], values[i + 1]
        mass += 0.5 * (pa + pb) * h
        # int_a^{a+h} mu (pa + (pb - pa)(mu - a)/h) dmu
        mean += pa * (a * h + h * h / 2) + (pb - pa) * (a * h / 2 + h * h / 3)
    return 2 * 3.141592653589793 * mass, mean / mass


def main():
    exe, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    pbrt_file = os.path.join(work, "milk.pbrt")
    xml_file = os.path.join(work, "milk.xml")
    for f in (pbrt_file, xml_file):
        if os.path.exists(f):
            os.remove(f)

    r = run(exe, ["--medium", "milk", *GRID, "--json", "-q", "--export", "pbrt-v4", pbrt_file])
    check(r.returncode == 0, f"pbrt export exits 0 ({r.returncode}: {r.stderr})")
    props = json.loads(r.stdout)
    lam = props["wavelengths_nm"]
    ss, sa, g = props["sigma_s_per_mm"], props["sigma_a_per_mm"], props["g"]
    reduced = [s * (1 - gi) for s, gi in zip(ss, g)]

    name, params = parse_pbrt(open(pbrt_file).read())
    check(name == "milk", "pbrt: medium named milk")
    check(params["type"] == ("string", ["homogeneous"]), "pbrt: homogeneous")
    check(params["scale"] == ("float", [1.0]), "pbrt: scale 1 (per mm)")
    g_star = params["g"][1][0]
    check(0 < g_star < min(g), f"pbrt: delta-M g* = {g_star} in (0, min g(lambda))")
    a = check_padded(pairs(params["sigma_a"][1]), lam, sa, "pbrt sigma_a")
    s = check_padded(pairs(params["sigma_s"][1]), lam, ss, "pbrt sigma_s")
    for i in range(len(lam)):
        close(a[i], sa[i], 1e-5, f"pbrt sigma_a at {lam[i]} nm")
        close(s[i] * (1 - g_star), reduced[i], 1e-4, f"pbrt sigma_s (1 - g) at {lam[i]} nm")

    r = run(exe, ["--medium", "milk", *GRID, "-q", "--tabphase-size", "257",
                  "--export", "mitsuba3", xml_file, "--export-name", "whole_milk"])
    check(r.returncode == 0, f"mitsuba export exits 0 ({r.returncode}: {r.stderr})")
    root = ET.parse(xml_file).getroot()
    check(root.tag == "scene" and root.get("version", "").startswith("3."), "mitsuba: <scene 3.x>")
    med = root.find("medium")
    check(med is not None and med.get("type") == "homogeneous", "mitsuba: homogeneous medium")
    check(med.get("id") == "whole_milk", "mitsuba: --export-name sets the id")
    spec = {e.get("name"): [tuple(float(x) for x in p.split(":")) for p in e.get("value").split(",")]
            for e in med.findall("spectrum")}
    alb = check_padded(spec["albedo"], lam, None, "mitsuba albedo")
    st = check_padded(spec["sigma_t"], lam, None, "mitsuba sigma_t")
    check(med.find("float[@name='scale']").get("value") == "1", "mitsuba: scale 1 (per mm)")
    phase = med.find("phase")
    check(phase.get("type") == "tabphase", "mitsuba: tabphase")
    values = [float(v) for v in phase.find("string[@name='values']").get("value").split(",")]
    check(len(values) == 257 and min(values) >= 0, "mitsuba: 257 values >= 0")
    check(values[-1] == values[-2], "mitsuba: the forward peak is cut in the last cell")
    check(values[-1] > 100 * values[0], "mitsuba: forward (cos = 1, last) >> backward")
    mass, g_tab = table_mass_and_mean(values)
    close(mass, 1.0, 1e-6, "mitsuba: the table is normalised")
    # The table is the sigma_s-weighted mean phase with its peak cut: its mean cosine lies a
    # little below that mean's g, the sigma_s-weighted mean of g(lambda).
    g_mean = sum(x * y for x, y in zip(ss, g)) / sum(ss)
    check(g_mean - 0.1 < g_tab < g_mean, f"mitsuba: table mean cosine {g_tab} below {g_mean}")
    for i in range(len(lam)):
        close(st[i] * (1 - alb[i]), sa[i], 1e-4, f"mitsuba sigma_a at {lam[i]} nm")
        close(st[i] * alb[i] * (1 - g_tab), reduced[i], 1e-4,
              f"mitsuba sigma_s (1 - g) at {lam[i]} nm")

    # Refusals: exit 1 (usage) or 2 (cannot write), no file written.
    bad = os.path.join(work, "bad.out")
    cases = [
        (["--medium", "milk", "--tabphase-size", "64", "--export", "pbrt-v4", bad], 1,
         "--tabphase-size applies to --export mitsuba3 only"),
        (["--medium", "milk", "--tabphase-size", "64"], 1, "applies to --export only"),
        (["--medium", "milk", "--export", "blender", bad], 1, "unknown format 'blender'"),
        (["--medium", "milk", "--export", "mitsuba3", bad, "--export-name", "a b"], 1,
         "may hold only letters"),
        (["--medium", "milk", "--export", "mitsuba3", bad, "--tabphase-size", "2"], 1,
         "outside [3, 100000]"),
        (["--m", "1.5", "--x", "1", "--export", "pbrt-v4", bad], 1, "more than one form"),
        (["--medium", "milk", "--export", "pbrt-v4", os.path.join(work, "no", "dir.pbrt")], 2,
         "does not exist"),
    ]
    for args, rc, msg in cases:
        r = run(exe, args + ["-q"])
        check(r.returncode == rc, f"{args}: exit {r.returncode}, expected {rc}")
        check(msg in r.stderr, f"{args}: message '{msg}' in: {r.stderr.strip()}")
        check(not os.path.exists(bad), f"{args}: no output written")

    print(f"{checks[0] - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
