// SPDX-License-Identifier: MIT
#pragma once

// Which of hdr-render's flags act in which mode (issue #20: a flag acts or is refused, as in
// mie-props), and the strict --size parser.

#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "hdr/core/error.h"

namespace hdr_render {

enum class Mode {
    kCombine,  ///< --combine PART...: the parts carry their settings; only -o, -q, --threads
    kSlab,     ///< --scene slab --json: R and T of the slab on stdout, no image, no file
    kImage,    ///< a render of a built-in scene to -o
};

/// kInvalidArgument naming each given flag that does not act in `mode` (for kImage: with
/// --medium `medium`, one of milk, water, ice, hg; other names are left to the medium lookup).
hdr::Result<void> check_flags(const CLI::App& app, Mode mode, const std::string& medium);

/// "WxH" with two positive decimal integers and nothing else ("64x64x3", "64x", "-5x5" are
/// kInvalidArgument naming --size).
hdr::Result<std::pair<int, int>> parse_size(const std::string& text);

}  // namespace hdr_render
