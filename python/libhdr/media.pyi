# SPDX-License-Identifier: MIT
# Type stubs for libhdr.media (bulk optical properties from composition; coefficients in mm^-1,
# wavelengths in nm within [375, 775]).

from typing import Any, Callable, Sequence

import numpy.typing as npt

Wavelengths = Sequence[float] | npt.ArrayLike | None
Progress = Callable[[float], object] | None

def milk(
    *,
    fat: float = 3.5,
    protein: float = 3.4,
    homogenization_mpa: float | None = None,
    riboflavin_mg_per_100g: float = 0.17,
    wavelengths: Wavelengths = None,
    phase_tables: bool = False,
    threads: int = 0,
    progress: Progress = None,
) -> dict[str, Any]: ...
def water(
    *,
    salinity_ppt: float = 35.0,
    temperature_c: float = 20.0,
    minerals: float = 0.0,
    algae: float = 0.0,
    chlorophyll_kg_m3: float = 3.0,
    wavelengths: Wavelengths = None,
    phase_tables: bool = False,
    threads: int = 0,
    progress: Progress = None,
) -> dict[str, Any]: ...
def ice(
    *,
    temperature_c: float = -5.0,
    salinity_ppt: float = 4.0,
    density_g_cm3: float = 0.9,
    wavelengths: Wavelengths = None,
    phase_tables: bool = False,
    threads: int = 0,
    progress: Progress = None,
) -> dict[str, Any]: ...
