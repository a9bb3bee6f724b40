# SPDX-License-Identifier: MIT
"""libhdr.tonemap_linear / tonemap_ward: the tone-map tool's output, properties of the curve,
zero-copy and copied inputs giving the same result, and errors."""

import numpy as np
import pytest

import libhdr
from conftest import run_app


def test_ward_equals_the_cpp_tool(shared_data, tmp_path):
    src = shared_data / "hdr" / "grace.hdr"
    run_app("tone-map", "-q", "--human", "--bits", "16", src, "-o", tmp_path / "cli.tif")
    img, meta = libhdr.read(src)
    display, report = libhdr.tonemap_ward(img, human=True, view=meta.get("view"))
    libhdr.write(tmp_path / "py.tif", display, bits=16)
    assert np.array_equal(libhdr.read_codes(tmp_path / "py.tif"),
                          libhdr.read_codes(tmp_path / "cli.tif"))
    assert display.dtype == np.float32 and display.shape == img.shape
    assert 0.0 <= display.min() and display.max() <= 1.0
    assert report["applied"]["glare"] or "glare" in " ".join(report["notes"])
    assert report["fov_source"] == "default" and report["scale"] == 179.0
    cdf = report["curve"]["cdf"]
    assert np.all(np.diff(cdf) >= 0) and cdf[0] == 0 and cdf[-1] == pytest.approx(1)


def test_linear_equals_the_cpp_tool(shared_data, tmp_path):
    src = shared_data / "hdr" / "uffizi.hdr"
    run_app("tone-map", "-q", "--op", "linear", "--range", "0.05", "--bits", "16", src, "-o",
            tmp_path / "cli.png")
    img, _ = libhdr.read(src)
    display, report = libhdr.tonemap_linear(img, mode="lower", range_fraction=0.05)
    libhdr.write(tmp_path / "py.png", display, bits=16)
    assert np.array_equal(libhdr.read_codes(tmp_path / "py.png"),
                          libhdr.read_codes(tmp_path / "cli.png"))
    assert report["white"] == pytest.approx(0.05 * report["max_value"])
    assert report["clipped_pixels"] > 0


def test_linear_values():
    """mode="exposure", linear transfer: v = Y 2^stops / 1 per pixel, RGB scaled alike."""
    img = np.full((4, 6, 3), 0.25, np.float32)
    img[0, 0] = [0.5, 0.25, 0.125]
    out, rep = libhdr.tonemap_linear(img, mode="exposure", exposure=1.0, transfer="linear")
    assert np.allclose(out[1:], 0.5, atol=1e-6)
    assert np.allclose(out[0, 0], [1.0, 0.5, 0.25], atol=1e-6)
    assert rep["scale"] == pytest.approx(2.0)
    srgb, _ = libhdr.tonemap_linear(img, mode="exposure", exposure=1.0)
    assert srgb[1, 1, 0] == pytest.approx(1.055 * 0.5 ** (1 / 2.4) - 0.055, abs=1e-5)
    g, _ = libhdr.tonemap_linear(img, mode="exposure", exposure=1.0, transfer="gamma", gamma=2.0)
    assert g[1, 1, 0] == pytest.approx(0.5**0.5, abs=1e-5)


def test_zero_copy_and_copied_inputs_agree(shared_data):
    img, meta = libhdr.read(shared_data / "hdr" / "grace.hdr")
    before = libhdr._testing.input_copies()
    a, _ = libhdr.tonemap_ward(img)
    assert libhdr._testing.input_copies() == before  # read() output is used in place
    b, _ = libhdr.tonemap_ward(np.array(img))  # a plain NumPy copy is copied in
    assert libhdr._testing.input_copies() == before + 1
    c, _ = libhdr.tonemap_ward(np.asfortranarray(img))  # any layout
    assert np.array_equal(a, b) and np.array_equal(a, c)
    # The consuming path must not touch the caller's array.
    foreign = np.array(img)
    libhdr.tonemap_linear(foreign)
    assert np.array_equal(foreign, img)
    # grey in, grey out
    grey, _ = libhdr.tonemap_ward(img[..., 1])
    assert grey.shape == img.shape[:2] + (1,)


def test_view_sets_the_field_of_view(shared_data):
    img, _ = libhdr.read(shared_data / "hdr" / "grace.hdr")
    _, rep = libhdr.tonemap_ward(img, view="-vta -vh 180 -vv 180")
    assert rep["fov_source"] == "VIEW metadata" and rep["fov"][0] == pytest.approx(180)
    _, rep = libhdr.tonemap_ward(img, fov=60)
    assert rep["fov_source"] == "parameter" and rep["fov"][0] == pytest.approx(60)
    with pytest.raises(ValueError):
        libhdr.tonemap_ward(img, view="-vh abc")


def test_human_parts_and_progress(shared_data):
    img, _ = libhdr.read(shared_data / "hdr" / "grace.hdr")
    seen = []
    _, rep = libhdr.tonemap_ward(img, human=True, glare=False, progress=seen.append)
    assert rep["applied"]["glare"] is False
    assert seen and seen[-1] == 1.0 and seen == sorted(seen)


def test_errors():
    img = np.ones((8, 8, 3), np.float32)
    with pytest.raises(TypeError, match="float32"):
        libhdr.tonemap_ward(img.astype(np.float16))
    with pytest.raises(ValueError, match="gamma applies only"):
        libhdr.tonemap_ward(img, gamma=2.2)
    with pytest.raises(ValueError, match="srgb, gamma, linear"):
        libhdr.tonemap_ward(img, transfer="log")
    with pytest.raises(ValueError, match="ld-max"):
        libhdr.tonemap_ward(img, ld_min=10, ld_max=5)
    with pytest.raises(ValueError, match="needs range_fraction"):
        libhdr.tonemap_linear(img, mode="lower")
    with pytest.raises(ValueError, match="percentile applies only"):
        libhdr.tonemap_linear(img, percentile=50)
    with pytest.raises(ValueError, match="whole, lower, percentile, exposure"):
        libhdr.tonemap_linear(img, mode="max")
    with pytest.raises(ValueError) as e:
        libhdr.tonemap_linear(np.ones((8, 8, 2), np.float32))
    assert e.value.code == "unsupported"
