# SPDX-License-Identifier: MIT
# Type stubs for libhdr.mie (Lorenz-Mie theory for one sphere; m = n + 1j*k, k >= 0 absorbs).

from typing import Any, Sequence

import numpy.typing as npt

def sphere(
    m: complex,
    x: complex | Sequence[float] | npt.ArrayLike,
    angles: Sequence[float] | npt.ArrayLike | None = None,
) -> dict[str, Any]: ...
def sphere_physical(
    n_particle: complex,
    radius_um: float,
    wavelength_um: float,
    n_medium: complex = 1.0,
    angles: Sequence[float] | npt.ArrayLike | None = None,
) -> dict[str, Any]: ...
