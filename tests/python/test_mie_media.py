# SPDX-License-Identifier: MIT
"""libhdr.mie and libhdr.media: Bohren & Huffman's published values, the mie-props tool's
JSON (the C++ results), properties of the phase function, and errors."""

import json
import math

import numpy as np
import pytest

import libhdr
import libhdr.media
from libhdr.mie import sphere, sphere_physical
from conftest import run_app

BH_X = 2 * math.pi * 0.525 / 0.6328  # Bohren & Huffman (1983), Appendix A: m = 1.55


def test_bohren_huffman_appendix_a():
    """B&H Appendix A, BHMIE example output (printed to 5 decimals) and its angular table
    (S11 normalised to 1 at 0 degrees, 6 significant digits; the rows tests/mie/sphere_test.cpp
    also checks)."""
    r = sphere(1.55, BH_X, angles=[0, 9, 45, 90, 144])
    for key, published in (("q_ext", 3.10543), ("q_sca", 3.10543), ("q_back", 2.92534),
                           ("g", 0.63314)):
        assert abs(r[key] - published) <= 0.5e-5, key
    assert r["q_abs"] == pytest.approx(0, abs=1e-12) and r["x"] == BH_X and r["m"] == 1.55
    s11 = (np.abs(r["s1"]) ** 2 + np.abs(r["s2"]) ** 2) / 2
    s11 /= s11[0]
    assert np.allclose(s11, [1.0, 0.785390, 0.0701845, 0.0124601, 0.0160243], rtol=1e-5)


def test_sphere_equals_mie_props(tmp_path):
    """The same numbers as the C++ tool (its JSON prints 17 significant digits)."""
    for m, x in (("1.55+0i", 5.21282), ("1.33+0.01i", 100.0), ("1.5+1i", 0.1)):
        out = json.loads(run_app("mie-props", "--m", m, "--x", x, "--angles", "0,30,90,180",
                                 "--json").stdout)
        r = sphere(complex(m.replace("i", "j")), x, angles=[0, 30, 90, 180])
        assert r["n_terms"] == out["n_terms"]
        for ours, theirs in (("q_ext", "qext"), ("q_sca", "qsca"), ("q_abs", "qabs"),
                             ("q_back", "qback"), ("g", "g")):
            assert r[ours] == out[theirs], (m, x, ours)
        for k, a in enumerate(out["angles"]):
            assert r["s1"][k] == complex(*a["s1"]) and r["s2"][k] == complex(*a["s2"])


def test_phase_function_is_normalised_and_its_mean_cosine_is_g():
    """2 pi * integral of p(mu) dmu over [-1, 1] = 1 and <cos theta> = g (pbrt media_test's
    properties), by Simpson's rule on 20001 angles."""
    theta = np.linspace(0, 180, 20001)
    for m, x in ((1.33, 3.0), (1.5 + 0.01j, 20.0), (2.0, 0.5)):
        r = sphere(m, x, angles=theta)
        mu = np.cos(np.radians(theta))
        w = np.sin(np.radians(theta)) * np.radians(theta[1] - theta[0])
        simpson = np.ones_like(theta)
        simpson[1:-1:2], simpson[2:-1:2] = 4, 2
        integral = 2 * math.pi * np.sum(r["phase"] * w * simpson) / 3
        mean_cos = 2 * math.pi * np.sum(r["phase"] * mu * w * simpson) / 3
        assert integral == pytest.approx(1.0, abs=1e-6)
        assert mean_cos == pytest.approx(r["g"], abs=1e-6)


def test_sweep_equals_scalar_calls():
    xs = np.linspace(0.5, 30, 12)
    sweep = sphere(1.33 + 0.001j, xs, angles=[0, 90])
    assert sweep["q_sca"].shape == (12,) and sweep["s1"].shape == (12, 2)
    for i, x in enumerate(xs):
        one = sphere(1.33 + 0.001j, x, angles=[0, 90])
        assert sweep["q_ext"][i] == one["q_ext"] and sweep["g"][i] == one["g"]
        assert np.array_equal(sweep["s2"][i], one["s2"])
        assert np.array_equal(sweep["phase"][i], one["phase"])
    assert np.array_equal(sweep["x"], xs)


def test_physical_form():
    r = sphere_physical(1.5 + 0.001j, radius_um=0.5, wavelength_um=0.55, n_medium=1.33)
    x = 2 * math.pi * 0.5 * 1.33 / 0.55
    s = sphere((1.5 + 0.001j) / 1.33, x)
    assert r["q_sca"] == pytest.approx(s["q_sca"], rel=1e-12)
    assert r["c_sca"] == pytest.approx(s["q_sca"] * math.pi * 0.25, rel=1e-12)
    assert r["c_ext"] - r["c_sca"] == pytest.approx(r["c_abs"], rel=1e-9)


def test_mie_errors():
    with pytest.raises(ValueError, match="180"):
        sphere(1.5, 1.0, angles=[200])
    with pytest.raises(ValueError) as e:
        sphere(1.5, 1e7)
    assert e.value.code == "invalid_argument"
    with pytest.raises(ValueError, match=r"x\[1\]"):
        sphere(1.5, [1.0, 0.0, 2.0])
    with pytest.raises(ValueError):
        sphere_physical(1.5, radius_um=-1, wavelength_um=0.5)


def test_milk_equals_mie_props():
    """libhdr.media.milk = mie-props --medium milk (JSON with 6 significant digits)."""
    out = json.loads(run_app("mie-props", "--medium", "milk", "--fat", "1.5", "--protein",
                             "3.2", "--homogenization-mpa", "10", "--json", "--quiet").stdout)
    r = libhdr.media.milk(fat=1.5, protein=3.2, homogenization_mpa=10)
    assert np.array_equal(r["wavelengths_nm"], out["wavelengths_nm"])
    for key in ("sigma_s_per_mm", "sigma_a_per_mm", "sigma_t_per_mm", "g"):
        assert np.allclose(r[key], out[key], rtol=6e-6, atol=0), key
    for key in ("sigma_s_per_mm", "sigma_a_per_mm", "g"):
        assert np.allclose(r["rgb"][key], out["rgb"][key], rtol=6e-6), key
    assert set(r["species"]) == {"fat", "casein"}
    assert np.allclose(r["species"]["fat"]["sigma_s_per_mm"] +
                       r["species"]["casein"]["sigma_s_per_mm"], r["sigma_s_per_mm"],
                       rtol=1e-9)
    assert r["composition"]["fat_volume_fraction"] == pytest.approx(
        (1.5 / 0.915) / (100 / 1.030))  # milk.h: (w_fat / 0.915) / (100 / 1.030)


def test_water_ice_grids_and_phase_tables():
    wl = np.arange(400, 701, 50)
    w = libhdr.media.water(minerals=1e-6, wavelengths=wl, phase_tables=True)
    assert np.array_equal(w["wavelengths_nm"], wl)
    assert w["phase"].shape == (len(wl), len(w["phase_theta"]))
    assert np.all(w["sigma_t_per_mm"] >= w["sigma_s_per_mm"])
    ice = libhdr.media.ice(temperature_c=-10, wavelengths=[450, 550, 650])
    assert ice["composition"]["air_volume_fraction"] > 0 and len(ice["g"]) == 3
    with pytest.raises(ValueError, match="evenly spaced"):
        libhdr.media.milk(wavelengths=[400, 450, 600])
    with pytest.raises(ValueError, match="375"):
        libhdr.media.milk(wavelengths=[300, 400])
    with pytest.raises(ValueError, match="50"):
        libhdr.media.milk(homogenization_mpa=80)
    with pytest.raises(ValueError):
        libhdr.media.ice(temperature_c=5)
    seen = []
    libhdr.media.ice(wavelengths=[500, 550], progress=seen.append)
    assert seen and seen[-1] == 1.0
