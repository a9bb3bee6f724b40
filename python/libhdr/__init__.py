# SPDX-License-Identifier: MIT
"""libhdr: HDR imaging from Python (the C++ library libhdr, through pybind11).

See help(libhdr._libhdr) for the conventions (arrays, errors, threads, Ctrl-C) and
help(libhdr.<function>) for each call.
"""

import sys as _sys

from . import _libhdr
from ._libhdr import (
    NotConvergedError,
    __version__,
    align,
    exposure_info,
    exposures_from_exif,
    merge,
    merge_files,
    read,
    read_codes,
    recover_response,
    render,
    tonemap_linear,
    tonemap_ward,
    write,
)

__doc__ = _libhdr.__doc__

mie = _libhdr.mie
media = _libhdr.media
_testing = _libhdr._testing

# `import libhdr.mie` and `from libhdr.media import milk` work like ordinary submodules.
for _name, _module in (("mie", mie), ("media", media)):
    _module.__name__ = __name__ + "." + _name
    _sys.modules[_module.__name__] = _module
    for _f in vars(_module).values():
        if callable(_f) and getattr(_f, "__module__", None) is not None:
            _f.__module__ = _module.__name__

for _f in (align, exposure_info, exposures_from_exif, merge, merge_files, read, read_codes,
           recover_response, render, tonemap_linear, tonemap_ward, write, NotConvergedError):
    _f.__module__ = __name__

__all__ = [
    "NotConvergedError",
    "__version__",
    "align",
    "exposure_info",
    "exposures_from_exif",
    "media",
    "merge",
    "merge_files",
    "mie",
    "read",
    "read_codes",
    "recover_response",
    "render",
    "tonemap_linear",
    "tonemap_ward",
    "write",
]

del _name, _module, _f
