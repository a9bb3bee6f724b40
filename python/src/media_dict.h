// SPDX-License-Identifier: MIT
#pragma once

// OpticalProperties as a dict of arrays (libhdr.media.*), and back into a render::Medium
// (libhdr.render(medium=dict)).

#include <memory>

#include "hdr/media/optical_properties.h"
#include "hdr/render/medium.h"

#include "common.h"

namespace hdr::python {

/// The dict libhdr.media.* return (see their docstrings).
py::dict properties_to_dict(const media::OpticalProperties& p);

/// A medium from such a dict: Mie phase tables when it holds "phase" and "phase_theta", else
/// Henyey-Greenstein with its "g". Also accepts scalars sigma_s_per_mm, sigma_a_per_mm, g
/// without "wavelengths_nm" (a grey HG medium). `ior` receives the real bulk index near 550 nm
/// when the dict has "bulk_index" (else 1.33, as hdr-render's hg medium).
std::shared_ptr<const render::Medium> medium_from_dict(const py::dict& d, float* ior);

}  // namespace hdr::python
