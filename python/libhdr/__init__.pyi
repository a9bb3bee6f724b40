# SPDX-License-Identifier: MIT
# Type stubs for libhdr (the functions are in the extension module libhdr._libhdr; see their
# docstrings for units, ranges and errors).

import os
from typing import Any, Callable, Literal, Mapping, Sequence, overload

import numpy as np
import numpy.typing as npt

from . import media as media
from . import mie as mie

__version__: str

PathLike = str | os.PathLike[str]
FloatImage = npt.NDArray[np.float32]
Frame = npt.NDArray[np.uint8] | npt.NDArray[np.uint16]
Curve = npt.NDArray[np.float64]
Progress = Callable[[float], object] | None
Weighting = Literal["hat", "triangle", "gaussian", "uniform"]
Transfer = Literal["srgb", "gamma", "linear"]
Metadata = dict[str, str | list[str]]

class NotConvergedError(RuntimeError):
    code: str

# --- Files ----------------------------------------------------------------------------------

def read(path: PathLike) -> tuple[FloatImage, Metadata]: ...
def write(
    path: PathLike,
    image: FloatImage,
    metadata: Mapping[str, str | float | Sequence[str]] | None = None,
    *,
    half: bool | None = None,
    compression: Literal["none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa",
                         "dwab"] | None = None,
    bits: Literal[8, 16] | None = None,
    quality: int | None = None,
) -> None: ...
def read_codes(path: PathLike) -> Frame: ...
def exposures_from_exif(paths: Sequence[PathLike]) -> list[float]: ...
def exposure_info(path: PathLike) -> dict[str, float | str | None]: ...

# --- Response and merging -------------------------------------------------------------------

def recover_response(
    frames: Sequence[Frame],
    exposures: Sequence[float] | npt.ArrayLike,
    *,
    lambda_: float = 30.0,
    samples: int = 1000,
    weighting: Weighting = "hat",
    loss: Literal["none", "huber", "cauchy"] = "none",
    loss_scale: float = 0.1,
    monotonic: bool = True,
    max_iterations: int = 50,
    sixteen_bit: Literal["binned", "linear"] = "binned",
    levels_16bit: int = 1024,
    seed: int = 1,
    threads: int = 0,
    progress: Progress = None,
) -> tuple[Curve, dict[str, Any]]: ...
@overload
def merge(
    frames: Sequence[Frame],
    exposures: Sequence[float] | npt.ArrayLike,
    response: Curve | Literal["linear"] | None = None,
    *,
    align: bool = False,
    shifts: Sequence[tuple[int, int]] | None = None,
    refine: bool | None = None,
    weighting: Weighting = "hat",
    mean: Literal["arithmetic", "log"] = "arithmetic",
    weight_by_exposure: bool = True,
    saturation_cutoff: float = 0.94,
    confidence: bool = False,
    lambda_: float | None = None,
    samples: int | None = None,
    threads: int = 0,
    progress: Progress = None,
    full_output: Literal[False] = False,
) -> tuple[FloatImage, FloatImage | None]: ...
@overload
def merge(
    frames: Sequence[Frame],
    exposures: Sequence[float] | npt.ArrayLike,
    response: Curve | Literal["linear"] | None = None,
    *,
    align: bool = False,
    shifts: Sequence[tuple[int, int]] | None = None,
    refine: bool | None = None,
    weighting: Weighting = "hat",
    mean: Literal["arithmetic", "log"] = "arithmetic",
    weight_by_exposure: bool = True,
    saturation_cutoff: float = 0.94,
    confidence: bool = False,
    lambda_: float | None = None,
    samples: int | None = None,
    threads: int = 0,
    progress: Progress = None,
    full_output: Literal[True],
) -> tuple[FloatImage, FloatImage | None, dict[str, Any]]: ...
@overload
def merge_files(
    paths: Sequence[PathLike],
    exposures: Sequence[float] | npt.ArrayLike | None = None,
    response: Curve | PathLike | None = None,
    *,
    align: bool = False,
    refine: bool | None = None,
    weighting: Weighting = "hat",
    mean: Literal["arithmetic", "log"] = "arithmetic",
    weight_by_exposure: bool = True,
    saturation_cutoff: float = 0.94,
    confidence: bool = False,
    lambda_: float | None = None,
    samples: int | None = None,
    threads: int = 0,
    progress: Progress = None,
    full_output: Literal[False] = False,
) -> tuple[FloatImage, FloatImage | None]: ...
@overload
def merge_files(
    paths: Sequence[PathLike],
    exposures: Sequence[float] | npt.ArrayLike | None = None,
    response: Curve | PathLike | None = None,
    *,
    align: bool = False,
    refine: bool | None = None,
    weighting: Weighting = "hat",
    mean: Literal["arithmetic", "log"] = "arithmetic",
    weight_by_exposure: bool = True,
    saturation_cutoff: float = 0.94,
    confidence: bool = False,
    lambda_: float | None = None,
    samples: int | None = None,
    threads: int = 0,
    progress: Progress = None,
    full_output: Literal[True],
) -> tuple[FloatImage, FloatImage | None, dict[str, Any]]: ...
def align(
    frames: Sequence[Frame], exposures: Sequence[float] | npt.ArrayLike
) -> tuple[list[tuple[int, int]], dict[str, Any]]: ...

# --- Tone mapping ---------------------------------------------------------------------------

def tonemap_linear(
    image: FloatImage,
    *,
    mode: Literal["whole", "lower", "percentile", "exposure"] = "whole",
    range_fraction: float | None = None,
    percentile: float | None = None,
    exposure: float = 0.0,
    transfer: Transfer = "srgb",
    gamma: float | None = None,
    threads: int = 0,
) -> tuple[FloatImage, dict[str, Any]]: ...
def tonemap_ward(
    image: FloatImage,
    *,
    human: bool = False,
    contrast: bool | None = None,
    glare: bool | None = None,
    color_loss: bool | None = None,
    acuity: bool | None = None,
    ld_min: float = 1.0,
    ld_max: float = 100.0,
    fov: float | None = None,
    scale: float | None = None,
    view: str | None = None,
    transfer: Transfer = "srgb",
    gamma: float | None = None,
    seed: int = 1,
    threads: int = 0,
    progress: Progress = None,
) -> tuple[FloatImage, dict[str, Any]]: ...

# --- Rendering ------------------------------------------------------------------------------

@overload
def render(
    *,
    scene: Literal["milk-glass", "sphere", "box", "slab"] = "milk-glass",
    medium: Literal["milk", "water", "ice"] | Mapping[str, Any] = "milk",
    spp: int = 16,
    size: tuple[int, int] = (256, 256),
    probe: PathLike | FloatImage | None = None,
    probe_scale: float = 1.0,
    ior: float | None = None,
    phase: Literal["mie", "hg"] | None = None,
    similarity: bool = False,
    glass_wall: float | None = None,
    glass_base: float | None = None,
    glass_ior: float | None = None,
    seed: int = 1,
    first_sample: int = 0,
    max_depth: int = 0,
    refractive_nee: bool = True,
    single_wavelength: bool = False,
    threads: int = 0,
    progress: Progress = None,
    full_output: Literal[False] = False,
) -> FloatImage: ...
@overload
def render(
    *,
    scene: Literal["milk-glass", "sphere", "box", "slab"] = "milk-glass",
    medium: Literal["milk", "water", "ice"] | Mapping[str, Any] = "milk",
    spp: int = 16,
    size: tuple[int, int] = (256, 256),
    probe: PathLike | FloatImage | None = None,
    probe_scale: float = 1.0,
    ior: float | None = None,
    phase: Literal["mie", "hg"] | None = None,
    similarity: bool = False,
    glass_wall: float | None = None,
    glass_base: float | None = None,
    glass_ior: float | None = None,
    seed: int = 1,
    first_sample: int = 0,
    max_depth: int = 0,
    refractive_nee: bool = True,
    single_wavelength: bool = False,
    threads: int = 0,
    progress: Progress = None,
    full_output: Literal[True],
) -> tuple[FloatImage, dict[str, Any]]: ...
