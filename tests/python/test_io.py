# SPDX-License-Identifier: MIT
"""libhdr.read / write / read_codes / exposures_from_exif: round trips, the C++ tools' files,
OpenCV's reader in the same process, and errors."""

import errno

import cv2
import numpy as np
import pytest

import libhdr
from conftest import MEMORIAL, run_app


def hdr_files(shared):
    files = sorted((shared / "hdr").glob("*.hdr")) + sorted((shared / "probes").glob("*.hdr"))
    assert files, "no .hdr files in the shared data"
    return files


def test_read_layout_and_metadata(shared_data):
    img, meta = libhdr.read(shared_data / "hdr" / "grace.hdr")  # os.PathLike accepted
    assert img.shape == (128, 256, 3) and img.dtype == np.float32
    assert img.flags["C_CONTIGUOUS"] and img.flags["WRITEABLE"]
    # README.txt of the shared data: max 3504, min 0; one comment line, EXPOSURE=1.
    assert 3000 < img.max() < 4000 and img.min() == 0.0
    assert meta["header_line"] == ["# Written by stb_image_write.h"]
    assert float(meta["exposure"]) == 1.0


def test_read_equals_cv2_imread_on_the_shared_hdr_files(shared_data):
    """Same pixels as OpenCV's RGBE reader, up to the documented decoding convention: libhdr
    decodes (M + 0.5) q (Ward, Radiance's colr_color), OpenCV M q, with q = 2^(E-136) per pixel.
    So per pixel ours - cv2 is one value d for all three channels, q = 2 d is a power of two, and
    cv2 / q gives the integer mantissas 0..255 (HDR Shop's grace_probe.hdr stores some
    unnormalised ones, M < 128); both are 0 where E = 0."""
    for path in hdr_files(shared_data):
        ours, _ = libhdr.read(path)
        theirs = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)[..., ::-1].astype(np.float64)
        assert ours.shape == theirs.shape
        black = ours.max(axis=2) == 0
        assert np.all(theirs[black] == 0), path
        d = ours[~black].astype(np.float64) - theirs[~black]
        assert np.all(d == d[:, :1]), path  # one exponent per pixel
        q = 2.0 * d[:, 0]
        mant, _ = np.frexp(q)
        assert np.all(mant == 0.5), path  # powers of two
        m = theirs[~black] / q[:, None]
        assert np.all(m == np.round(m)) and m.min() >= 0 and m.max() <= 255, path
        assert (~black).mean() > 0.5, path


def test_missing_file_is_file_not_found(tmp_path):
    path = tmp_path / "nope.hdr"
    with pytest.raises(FileNotFoundError) as e:
        libhdr.read(path)
    assert e.value.errno == errno.ENOENT and e.value.filename == str(path)
    assert "nope.hdr" in str(e.value) and e.value.code == "io_error"


def test_directory_is_os_error(tmp_path):
    d = tmp_path / "dir.hdr"
    d.mkdir()
    with pytest.raises(OSError) as e:
        libhdr.read(d)
    assert not isinstance(e.value, FileNotFoundError)
    assert "dir.hdr" in str(e.value)


def test_truncated_hdr_is_value_error_naming_the_file(shared_data, tmp_path):
    data = (shared_data / "hdr" / "grace.hdr").read_bytes()
    bad = tmp_path / "truncated.hdr"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError) as e:
        libhdr.read(bad)
    assert e.value.code == "corrupt_data"
    assert "truncated.hdr" in str(e.value)


def test_unknown_extension_is_value_error(tmp_path):
    p = tmp_path / "x.bmp"
    p.write_bytes(b"BM")
    with pytest.raises(ValueError, match=r"x\.bmp") as e:
        libhdr.read(p)
    assert e.value.code == "unsupported"


def test_bad_dtype_and_shape_name_the_expected_one(tmp_path):
    with pytest.raises(TypeError, match="float32"):
        libhdr.write(tmp_path / "a.exr", np.zeros((4, 4, 3), np.float64))
    with pytest.raises(TypeError, match="float32"):
        libhdr.write(tmp_path / "a.exr", [[0.0]])
    with pytest.raises(ValueError, match=r"\(H, W\) or \(H, W, C\).*\(2, 2, 2, 3\)"):
        libhdr.write(tmp_path / "a.exr", np.zeros((2, 2, 2, 3), np.float32))
    assert not (tmp_path / "a.exr").exists()


def random_image(h=37, w=53, c=3, seed=0, scale=100.0):
    rng = np.random.default_rng(seed)
    return (rng.random((h, w, c)) ** 4 * scale).astype(np.float32)


@pytest.mark.parametrize("name, options, check", [
    ("f.exr", dict(half=False), "exact"),
    ("h.exr", dict(half=True, compression="piz"), "half"),
    ("p.pfm", {}, "exact"),
    ("r.hdr", {}, "rgbe"),
])
def test_float_round_trips(tmp_path, name, options, check):
    img = random_image()
    path = tmp_path / name
    libhdr.write(path, img, **options)
    back, _ = libhdr.read(path)
    assert back.shape == img.shape
    if check == "exact":
        assert np.array_equal(back, img)
    elif check == "half":
        assert np.array_equal(back, img.astype(np.float16).astype(np.float32))
    else:
        # rgbe.h: |decoded - v| <= 2^(E-137), E the exponent of the pixel's largest channel.
        _, e = np.frexp(img.max(axis=2))
        bound = np.ldexp(1.0, e - 9)[..., None]
        assert np.all(np.abs(back.astype(np.float64) - img) <= bound * (1 + 1e-6))


def test_ldr_round_trips(tmp_path):
    img = random_image(scale=1.0)
    libhdr.write(tmp_path / "a.png", img, bits=16)
    back, _ = libhdr.read(tmp_path / "a.png")
    codes = libhdr.read_codes(tmp_path / "a.png")
    # io/ldr.cpp rounds in float: truncate(v * max_code + 0.5f).
    expected = np.trunc(img * np.float32(65535) + np.float32(0.5))
    assert codes.dtype == np.uint16 and np.array_equal(codes, expected)
    assert np.allclose(back, codes / 65535.0, rtol=0, atol=6e-8)
    assert np.array_equal(codes, cv2.imread(str(tmp_path / "a.png"), cv2.IMREAD_UNCHANGED)[..., ::-1])
    libhdr.write(tmp_path / "a.tif", img)  # 8 bits by default
    codes8 = libhdr.read_codes(tmp_path / "a.tif")
    expected8 = np.trunc(img * np.float32(255) + np.float32(0.5))
    assert codes8.dtype == np.uint8 and np.array_equal(codes8, expected8)
    smooth = np.stack(np.meshgrid(np.linspace(0, 1, 64), np.linspace(0.2, 0.8, 48)) +
                      [np.full((48, 64), 0.5)], axis=2).astype(np.float32)
    libhdr.write(tmp_path / "a.jpg", smooth, quality=100)
    jpg, _ = libhdr.read(tmp_path / "a.jpg")
    assert jpg.shape == smooth.shape and np.abs(jpg - smooth).max() < 0.02


def test_grey_and_alpha(tmp_path):
    grey = random_image(c=1)[..., 0]  # (H, W) is one channel
    libhdr.write(tmp_path / "g.exr", grey, half=False)
    back, _ = libhdr.read(tmp_path / "g.exr")
    assert back.shape == grey.shape + (1,) and np.array_equal(back[..., 0], grey)
    rgba = random_image(c=4)
    libhdr.write(tmp_path / "a.exr", rgba, half=False)
    assert np.array_equal(libhdr.read(tmp_path / "a.exr")[0], rgba)


def test_metadata_round_trip(tmp_path):
    img = random_image()
    meta = {"view": "-vtv -vh 45 -vv 30", "header_line": ["made by test_io"], "exposure": 2.0}
    libhdr.write(tmp_path / "m.hdr", img, meta)
    back, m = libhdr.read(tmp_path / "m.hdr")
    assert m["view"] == "-vtv -vh 45 -vv 30"
    assert "made by test_io" in m["header_line"]
    assert float(m["exposure"]) == 2.0
    # The writer multiplies the pixels by EXPOSURE and the reader divides it out again; the
    # RGBE error is within half a mantissa step of the pixel's largest channel.
    bound = img.max(axis=2, keepdims=True) / 256
    assert np.all(np.abs(back - img) <= bound)
    with pytest.raises(TypeError, match="metadata"):
        libhdr.write(tmp_path / "n.hdr", img, {"view": object()})


def test_options_that_do_not_apply_are_refused(tmp_path):
    img = random_image()
    with pytest.raises(ValueError, match="compression applies to .exr only"):
        libhdr.write(tmp_path / "a.hdr", img, compression="piz")
    with pytest.raises(ValueError, match="half applies to .exr only"):
        libhdr.write(tmp_path / "a.pfm", img, half=True)
    with pytest.raises(ValueError, match="bits"):
        libhdr.write(tmp_path / "a.exr", img, bits=16)
    with pytest.raises(ValueError, match="quality"):
        libhdr.write(tmp_path / "a.png", img, quality=90)
    with pytest.raises(ValueError, match="piz"):  # lists the valid names
        libhdr.write(tmp_path / "a.exr", img, compression="lzma")
    with pytest.raises(ValueError):
        libhdr.write(tmp_path / "a.png", img, bits=12)
    with pytest.raises(TypeError):
        libhdr.write(tmp_path / "a.exr", img, compresion="piz")  # misspelt: not ignored
    assert not any(tmp_path.iterdir())


def test_failed_write_leaves_no_file_and_keeps_the_target(tmp_path):
    target = tmp_path / "keep.hdr"
    target.write_bytes(b"precious")
    with pytest.raises(ValueError):
        libhdr.write(target, random_image(c=2))  # RGBE holds 3 channels
    assert target.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.hdr"]
    with pytest.raises(OSError):
        libhdr.write(tmp_path / "no" / "such" / "dir.exr", random_image())


def test_write_matches_the_cpp_converter(shared_data, tmp_path):
    """hdr-convert (C++) and libhdr.read + libhdr.write give the same bytes."""
    src = shared_data / "hdr" / "Cannon.exr"
    run_app("hdr-convert", src, tmp_path / "cli.hdr")
    img, meta = libhdr.read(src)
    libhdr.write(tmp_path / "py.hdr", img, meta)
    assert (tmp_path / "py.hdr").read_bytes() == (tmp_path / "cli.hdr").read_bytes()
    run_app("hdr-convert", shared_data / "hdr" / "grace.hdr", tmp_path / "cli.exr",
            "--exr-compression", "piz", "--float")
    img, meta = libhdr.read(shared_data / "hdr" / "grace.hdr")
    libhdr.write(tmp_path / "py.exr", img, meta, half=False, compression="piz")
    a, ma = libhdr.read(tmp_path / "cli.exr")
    b, mb = libhdr.read(tmp_path / "py.exr")
    assert np.array_equal(a, b) and ma == mb


def test_read_codes_matches_cv2(shared_data):
    path = MEMORIAL / "memorial0066.png"
    if not path.exists():
        pytest.skip("Memorial stack not in the shared data")
    codes = libhdr.read_codes(path)
    assert codes.dtype == np.uint8 and codes.shape == (768, 512, 3)
    assert np.array_equal(codes, cv2.imread(str(path))[..., ::-1])


def test_exposures_from_exif(shared_data):
    stack = shared_data / "stacks" / "canon_s45"
    paths = sorted(stack.glob("img*.jpg"))[:4]
    ev = libhdr.exposures_from_exif(paths)
    info = libhdr.exposure_info(paths[0])
    assert info["f_number"] == pytest.approx(2.8) and info["exposure_time"] > 0
    # Same aperture and ISO throughout: the values are the shutter times (README.txt).
    times = [libhdr.exposure_info(p)["exposure_time"] for p in paths]
    assert ev == pytest.approx(times, rel=1e-12)
    with pytest.raises(FileNotFoundError) as e:
        libhdr.exposures_from_exif([paths[0], stack / "missing.jpg"])
    assert e.value.filename.endswith("missing.jpg")
    with pytest.raises(TypeError, match="list of paths"):
        libhdr.exposures_from_exif(str(paths[0]))
    with pytest.raises(ValueError, match=r"memorial0061\.png: no exposure time") as e:
        libhdr.exposures_from_exif(sorted(MEMORIAL.glob("*.png"))[:2])  # PNGs carry no EXIF
    assert e.value.code == "invalid_data"
