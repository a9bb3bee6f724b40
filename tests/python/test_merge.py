# SPDX-License-Identifier: MIT
"""libhdr.recover_response / merge / merge_files / align: the C++ tool's results, OpenCV's
CalibrateDebevec and MergeDebevec in the same process, a synthetic stack with known truth, and
errors."""

import numpy as np
import pytest

import cv2
import libhdr
from conftest import gamma_curve, memorial_stack, run_app, synthetic_bracket
from reexposure import reexposure_rms

MEMORIAL_ALL = [f"00{n}" for n in range(61, 77)]
MEMORIAL_SUBSET = [f"00{n}" for n in range(63, 71)]


def test_merge_files_equals_the_cpp_tool(shared_data, tmp_path):
    """libhdr.merge_files is hdr-merge: same frames, times and defaults give the same floats."""
    paths, times = memorial_stack(MEMORIAL_SUBSET)
    run_app("hdr-merge", "-q", "--times", ",".join(map(repr, times)), "--response-out",
            tmp_path / "resp.csv", "-o", tmp_path / "cli.pfm", *paths)
    cli, _ = libhdr.read(tmp_path / "cli.pfm")
    radiance, conf, info = libhdr.merge_files(paths, times, full_output=True)
    assert conf is None
    assert np.array_equal(radiance, cli)
    rows = [line.split(",") for line in (tmp_path / "resp.csv").read_text().splitlines()
            if line and line[0].isdigit()]
    csv = np.array([[float(v) for v in r[1:4]] for r in rows])
    assert np.allclose(info["curve"], csv, rtol=0, atol=1e-6)
    assert info["calibration"]["converged"] and info["refinement"]["iterations"] >= 0
    # The same frames as arrays through merge() (merge_frames) give the same map.
    frames = [libhdr.read_codes(p) for p in paths]
    again, _ = libhdr.merge(frames, times)
    assert np.array_equal(again, radiance)
    # ... and the CSV back in as the response.
    given, _ = libhdr.merge_files(paths, times, response=tmp_path / "resp.csv")
    direct, _ = libhdr.merge(frames, times, response=csv)
    assert np.array_equal(given, direct)


def test_recover_and_merge_beat_opencv_on_a_synthetic_stack():
    """Known truth: a gamma-2.2 response and a seeded radiance map (conftest.synthetic_bracket).
    Our recovered curve and merged map are closer to the truth than OpenCV's
    CalibrateDebevec + MergeDebevec on the same frames (measured: curve RMS 0.046-0.069 vs
    0.066-0.111; map ln RMS 0.004 vs 0.053)."""
    frames, exposures, truth = synthetic_bracket(400, 300, exposures=(1 / 16, 1 / 4, 1, 4, 16))
    curve, report = libhdr.recover_response(frames, exposures)
    assert report["converged"] and report["samples_used"] == 1000
    bgr = [np.ascontiguousarray(f[..., ::-1]) for f in frames]
    response = cv2.createCalibrateDebevec().process(bgr, np.array(exposures, np.float32))
    cv_curve = np.log(response[:, 0, ::-1].astype(np.float64))
    z = np.arange(5, 251)
    true = gamma_curve()[z]

    def curve_rms(g):
        d = g[z] - true
        d -= d.mean(axis=0)  # both are defined up to a constant
        return np.sqrt(np.mean(d**2, axis=0))

    assert np.all(curve_rms(curve) < curve_rms(cv_curve))
    assert np.all(curve_rms(curve) < 0.08)

    ours, _ = libhdr.merge(frames, exposures)
    theirs = cv2.createMergeDebevec().process(bgr, np.array(exposures, np.float32), response)

    def map_rms(m):
        lr = np.log(m.astype(np.float64) / truth)
        lr -= np.median(lr)
        return np.sqrt(np.mean(lr**2))

    assert map_rms(ours) < 0.01
    assert map_rms(ours) < map_rms(theirs[..., ::-1])


@pytest.fixture(scope="module")
def memorial():
    paths, times = memorial_stack(MEMORIAL_ALL)
    frames = [libhdr.read_codes(p) for p in paths]
    bgr = [cv2.imread(p) for p in paths]
    # The padding (pure blue in some frame) breaks the camera model: mask it (README.txt).
    pad = np.zeros(frames[0].shape[:2], bool)
    for f in frames:
        pad |= (f[..., 0] == 0) & (f[..., 1] == 0) & (f[..., 2] == 255)
    return frames, bgr, times, ~pad


def test_memorial_against_opencv(shared_data, memorial):
    """On Debevec's Memorial stack: our map predicts the photographs better than OpenCV's
    (re-exposure RMS measured 6.37 vs 6.79 code values), and with OpenCV's own response and
    estimator (log mean, equal frame weights) our merge agrees with MergeDebevec (median
    |ln ratio| 0.019 where the middle frame is well exposed; OpenCV's weights are the hat + 1)."""
    frames, bgr, times, mask = memorial
    radiance, _, info = libhdr.merge(frames, times, full_output=True)
    response = cv2.createCalibrateDebevec().process(bgr, np.array(times, np.float32))
    cv_map = cv2.createMergeDebevec().process(bgr, np.array(times, np.float32), response)
    cv_map = cv_map[..., ::-1]
    cv_curve = np.log(response[:, 0, ::-1].astype(np.float64))
    ours = reexposure_rms(radiance, info["curve"], frames, times, mask)
    theirs = reexposure_rms(cv_map, cv_curve, frames, times, mask)
    assert ours < theirs

    same, _ = libhdr.merge(frames, times, cv_curve, mean="log", weight_by_exposure=False)
    mid = frames[len(frames) // 2]
    ok = mask[..., None] & (mid > 16) & (mid < 240) & (cv_map > 0) & (same > 0)
    lr = np.abs(np.log(same[ok] / cv_map[ok]))
    assert np.median(lr) < 0.03 and np.percentile(lr, 90) < 0.15


def test_bgr_views_and_uint16(bracket):
    frames, exposures, _ = bracket
    curve = gamma_curve()
    ref, _ = libhdr.merge(frames, exposures, curve)
    bgr = [np.ascontiguousarray(f[..., ::-1]) for f in frames]
    # Non-contiguous (reversed channel) views are read through their strides.
    view, _ = libhdr.merge([b[..., ::-1] for b in bgr], exposures, curve)
    assert np.array_equal(view, ref)
    wide = [f.astype(np.uint16) * 257 for f in frames]  # 16-bit codes of the same stack
    r16, _ = libhdr.merge(wide, exposures, gamma_curve(levels=65536))
    assert np.allclose(r16, ref, rtol=0.02)
    grey, _ = libhdr.merge([f[..., 1] for f in frames], exposures, curve)
    assert grey.shape == frames[0].shape[:2] + (1,)
    assert np.array_equal(grey[..., 0], libhdr.merge([f[..., 1:2] for f in frames], exposures,
                                                     curve)[0][..., 0])


def test_confidence_shifts_and_linear(bracket):
    frames, exposures, _ = bracket
    rad, conf = libhdr.merge(frames, exposures, "linear", confidence=True)
    assert conf.shape == rad.shape and conf.dtype == np.float32 and conf.max() > 0
    shifted = [frames[0], np.roll(frames[1], 2, axis=1), frames[2]]
    shifts, report = libhdr.align(shifted, exposures)
    assert len(shifts) == 3 and report["frames"][1]["shift"] == shifts[1]
    out, _ = libhdr.merge(shifted, exposures, "linear", shifts=[(0, 0), (-2, 0), (0, 0)])
    ref, _ = libhdr.merge(frames, exposures, "linear")
    assert np.array_equal(out[:, 2:-2], ref[:, 2:-2])


def test_progress_is_called_and_exceptions_propagate(bracket):
    frames, exposures, _ = bracket
    seen = []
    libhdr.merge(frames, exposures, progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] == 1.0 and 0 <= seen[0] < 1
    curve_seen = []
    libhdr.recover_response(frames, exposures, progress=curve_seen.append)
    assert curve_seen and curve_seen[-1] == 1.0

    class Stop(Exception):
        pass

    def stop(_):
        raise Stop()

    with pytest.raises(Stop):
        libhdr.merge(frames, exposures, progress=stop)
    with pytest.raises(TypeError, match="callable"):
        libhdr.merge(frames, exposures, progress=3)


def test_errors(bracket, tmp_path):
    frames, exposures, _ = bracket
    with pytest.raises(TypeError, match="uint8 or uint16"):
        libhdr.merge([f.astype(np.float32) for f in frames], exposures)
    with pytest.raises(TypeError, match="list of uint8"):
        libhdr.merge(frames[0], exposures)
    with pytest.raises(ValueError, match=r"frames\[1\].*shape"):
        libhdr.merge([frames[0], np.zeros((4, 4, 4), np.uint8)], exposures[:2])
    with pytest.raises(ValueError, match="frame 1") as e:
        libhdr.merge([frames[0], frames[1][:-1]], exposures[:2], "linear")
    assert e.value.code == "invalid_data"
    with pytest.raises(ValueError) as e:
        libhdr.merge(frames, exposures[:2], "linear")
    assert e.value.code == "invalid_argument"
    with pytest.raises(ValueError, match="same exposure value") as e:
        libhdr.merge(frames, [2.0] * len(frames), "linear")
    assert e.value.code == "invalid_data"
    with pytest.raises(ValueError, match="positive") as e:
        libhdr.merge(frames, [1.0, 0.0] + list(exposures[2:]), "linear")
    assert e.value.code == "invalid_data"
    with pytest.raises(ValueError, match="hat.*triangle"):
        libhdr.merge(frames, exposures, weighting="box")
    with pytest.raises(ValueError, match="refine applies only"):
        libhdr.merge(frames, exposures, "linear", refine=False)
    with pytest.raises(ValueError, match="lambda_ applies only"):
        libhdr.merge(frames, exposures, gamma_curve(), lambda_=10)
    with pytest.raises(ValueError, match="exclude each other"):
        libhdr.merge(frames, exposures, align=True, shifts=[(0, 0)] * 3)
    with pytest.raises(ValueError, match="unknown name 'gamma'"):
        libhdr.merge(frames, exposures, "gamma")
    with pytest.raises(ValueError, match="response"):
        libhdr.merge(frames, exposures, gamma_curve(levels=65536))  # 16-bit curve, 8-bit frames
    with pytest.raises(ValueError, match="lambda"):
        libhdr.recover_response(frames, exposures, lambda_=float("nan"))
    with pytest.raises(ValueError, match="binned, linear"):
        libhdr.recover_response(frames, exposures, sixteen_bit="log")
    with pytest.raises(FileNotFoundError) as e:
        libhdr.merge_files([tmp_path / "a.jpg", tmp_path / "b.jpg"], [1, 2])
    assert e.value.filename == str(tmp_path / "a.jpg")


def test_merge_files_with_exif_exposures(shared_data):
    stack = shared_data / "stacks" / "canon_s45"
    paths = sorted(stack.glob("img*.jpg"))[2:6]
    radiance, _, info = libhdr.merge_files(paths, response="linear", full_output=True)
    ev = libhdr.exposures_from_exif(paths)
    frames = [libhdr.read_codes(p) for p in paths]
    same, _ = libhdr.merge(frames, ev, "linear")
    assert np.array_equal(radiance, same)
    assert info["calibration"] is None and info["merge"]["pixels"] == 1024 * 768
