#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A Mie size sweep: Q_sca, Q_ext and g of a water droplet in air (m = 1.33 + 1e-8 i) for size
parameters 0.1 to 50 (one vectorised libhdr.mie.sphere call), printed as a table and, when
matplotlib is installed (Debian's python3-matplotlib), plotted to OUT_DIR/mie_sweep.png.
Without matplotlib the plot is skipped (with a note) and the exit status is still 0.
   Usage: mie_sweep.py OUT_DIR"""
import pathlib
import sys

import numpy as np

import libhdr

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
x = np.geomspace(0.1, 50, 400)
r = libhdr.mie.sphere(1.33 + 1e-8j, x)
for i in range(0, len(x), 50):
    print(f"x = {x[i]:7.3f}   Q_sca = {r['q_sca'][i]:.5f}   Q_ext = {r['q_ext'][i]:.5f}   "
          f"g = {r['g'][i]:.5f}")
# Large spheres: Q_ext -> 2 (the extinction paradox), checked on the last point.
print(f"x = {x[-1]:.0f}: Q_ext = {r['q_ext'][-1]:.4f} (tends to 2)")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed (apt-get install python3-matplotlib): plot skipped")
    sys.exit(0)

fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
a.semilogx(x, r["q_ext"], label="Q_ext")
a.semilogx(x, r["q_sca"], "--", label="Q_sca")
a.set_ylabel("efficiency")
a.legend()
b.semilogx(x, r["g"], color="C2")
b.set_ylabel("asymmetry g")
b.set_xlabel("size parameter x = 2 pi r / lambda")
fig.suptitle("Mie sweep, m = 1.33 (libhdr.mie.sphere)")
fig.savefig(out / "mie_sweep.png", dpi=100)
print(f"wrote {out / 'mie_sweep.png'}")
