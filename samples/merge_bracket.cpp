// SPDX-License-Identifier: MIT
// Assemble a bracketed exposure stack into a radiance map, as a photo tool would: exposure
// times from a stack file, the camera response recovered (Debevec & Malik, solved with Ceres),
// the frames merged, the result written as OpenEXR.
// Usage: sample_merge_bracket DATA_DIR OUT_DIR   (reads DATA_DIR/stack.txt)
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hdr/io/image_io.h"
#include "hdr/io/stack_file.h"
#include "hdr/pipeline/stack.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s DATA_DIR OUT_DIR\n", argv[0]);
        return 1;
    }
    const std::string out = argv[2];
    std::filesystem::create_directories(out);
    auto stack = hdr::io::read_stack_file(std::string(argv[1]) + "/stack.txt");
    if (!stack.ok()) {
        std::fprintf(stderr, "%s\n", stack.error().message.c_str());
        return 2;
    }
    std::vector<std::string> images;
    std::vector<double> seconds;
    for (const hdr::io::StackEntry& e : *stack) {
        images.push_back(e.image);
        seconds.push_back(e.seconds);
    }

    hdr::pipeline::StackParams params;  // recover the response; hat weights; arithmetic mean
    params.merge.confidence = true;     // also the per-pixel weight sum
    auto merged = hdr::pipeline::merge_stack(images, seconds, params);
    if (!merged.ok()) {
        std::fprintf(stderr, "%s\n", merged.error().message.c_str());
        return 3;
    }
    std::printf("response: %s\n", merged->calibration->to_string().c_str());
    if (merged->refinement) {
        std::printf("response %s\n", merged->refinement->to_string().c_str());
    }
    std::printf("merge: %s\n", merged->merged.report.to_string().c_str());
    // g(z) = ln f^-1(z): relative exposure at mid-grey and near white, green channel.
    const auto& g = merged->curve.g[1];
    std::printf("g(128) = %.3f, g(250) - g(128) = %.3f ln units\n", g[128], g[250] - g[128]);
    auto written = hdr::io::write_image(out + "/merged.exr", merged->merged.radiance);
    if (!written.ok()) {
        std::fprintf(stderr, "%s\n", written.error().message.c_str());
        return 2;
    }
    return 0;
}
