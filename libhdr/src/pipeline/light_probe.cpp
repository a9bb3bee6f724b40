// SPDX-License-Identifier: MIT
#include "hdr/pipeline/light_probe.h"

#include "hdr/io/image_io.h"

namespace hdr::pipeline {

Result<render::LightProbe> read_light_probe(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const Image image, io::read_image(path));
    return render::LightProbe::create(image, path);
}

}  // namespace hdr::pipeline
