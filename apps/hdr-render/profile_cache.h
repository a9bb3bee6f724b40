// SPDX-License-Identifier: MIT
#pragma once

// The diffuse profile of hdr-render --bssrdf: computed once per medium and simulation
// (hdr::render::DiffuseProfile::compute, tens of CPU seconds for milk) and kept in a text file
// keyed by DiffuseProfile::fingerprint, so that later renders read it in milliseconds.

#include <memory>
#include <string>

#include "hdr/core/error.h"
#include "hdr/render/bssrdf.h"

namespace hdr_render {

/// Where the profile of fingerprint `key` is cached when --bssrdf-table is not given:
/// $XDG_CACHE_HOME/libhdr/diffuse-profile-<key>.txt, else ~/.cache/libhdr/...; empty when
/// neither variable is set.
std::string default_profile_path(uint64_t key);

/// The profile of `medium` behind `ior` simulated with `params`: read from `table` when that
/// file holds it; else computed (progress on stderr unless `quiet`) and written to `table`
/// (its directory created; written to a temporary file and renamed, so no partial table is
/// left). `table` empty: computed and not cached. Errors: kInvalidData when `explicit_table`
/// and the file holds another medium's or simulation's table (it is not overwritten) or does
/// not parse; kIoError when it cannot be written (explicit tables only: a default cache that
/// cannot be written is skipped with a note on stderr); compute()'s errors.
hdr::Result<std::shared_ptr<const hdr::render::DiffuseProfile>> load_or_compute_profile(
    const hdr::render::Medium& medium,
    float ior,
    const hdr::render::ProfileParams& params,
    const std::string& table,
    bool explicit_table,
    bool quiet);

}  // namespace hdr_render
