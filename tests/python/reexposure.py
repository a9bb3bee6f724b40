# SPDX-License-Identifier: MIT
"""The re-exposure error shared by the Python merge tests and bench/bench_python.py."""

import numpy as np


def reexposure_rms(radiance, curve, frames, exposures, mask):
    """RMS code-value error of the frames predicted from the map (Debevec & Malik 1997,
    section 2.2): z = the level nearest in ln exposure to ln(L t) on the non-decreasing curve,
    over pixels in `mask` whose observed code is 10..245."""
    total, count = 0.0, 0
    ln_l = np.log(np.maximum(radiance.astype(np.float64), 1e-30))
    for c in range(3):
        g = np.maximum.accumulate(curve[:, c])
        mid = (g[1:] + g[:-1]) / 2
        for frame, t in zip(frames, exposures):
            obs = frame[..., c]
            ok = mask & (obs >= 10) & (obs <= 245)
            d = np.searchsorted(mid, ln_l[..., c][ok] + np.log(t)) - obs[ok].astype(np.int64)
            total += float(np.dot(d, d))
            count += d.size
    return (total / count) ** 0.5
