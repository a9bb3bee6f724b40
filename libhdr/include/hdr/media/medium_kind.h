// SPDX-License-Identifier: MIT
#pragma once

/// The names of the built-in medium models, for tools and configuration files that let the
/// user pick one.
///
/// Use this for: turning "milk", "water" or "ice" into the model to run (hdr/media/milk.h,
/// natural_water.h, ice.h), with an error that lists the valid names. Not for: the models'
/// parameters or results (those headers and hdr/media/optical_properties.h).

#include <string>
#include <string_view>

#include "hdr/core/error.h"

namespace hdr::media {

/// A built-in medium model.
enum class MediumKind {
    kMilk,   ///< compute_milk (milk.h)
    kWater,  ///< compute_water (natural_water.h)
    kIce,    ///< compute_ice (ice.h)
};

/// "milk", "water", "ice" (exact, lower case). An unknown name is an error
/// (kInvalidArgument) listing them: "unknown medium 'juice' (valid: milk, water, ice)".
Result<MediumKind> parse_medium_kind(std::string_view name);

/// The name parse_medium_kind accepts for `kind`.
const char* to_string(MediumKind kind);

/// The valid names, comma-separated in the order above ("milk, water, ice"), for help texts.
std::string medium_kind_names();

}  // namespace hdr::media
