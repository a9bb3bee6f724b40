// SPDX-License-Identifier: MIT
#pragma once

/// A light probe from a file: read, mapping told from the shape, probe built.
///
/// Use this for: `hdr-render --probe FILE` and any program that lights a render with a probe
/// on disk. Not for: a probe already in memory (render::LightProbe::create), or resampling
/// one (render::convert_probe).

#include <string>

#include "hdr/core/error.h"
#include "hdr/render/light_probe.h"

namespace hdr::pipeline {

/// Reads `path` (any format of hdr/io/image_io.h), tells its mapping from its shape (square:
/// angular map, 2:1: lat-long; render::probe_mapping_from_shape) and creates the probe
/// (render::LightProbe::create). Errors name the file: the reader's (kIoError, kCorruptData,
/// kUnsupported), the shape's (kUnsupported) or create's (kCorruptData for negative or
/// non-finite pixels).
Result<render::LightProbe> read_light_probe(const std::string& path);

}  // namespace hdr::pipeline
