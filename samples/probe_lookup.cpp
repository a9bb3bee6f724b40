// SPDX-License-Identifier: MIT
// Light-probe calls a renderer makes: look up radiance by direction, importance-sample the
// probe by luminance x solid angle, and remap it between lat-long and angular maps.
// Usage: sample_probe_lookup DATA_DIR OUT_DIR   (uses the built-in analytic sky as the probe)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "hdr/core/rng.h"
#include "hdr/io/image_io.h"
#include "hdr/render/light_probe.h"
#include "hdr/render/scene.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s DATA_DIR OUT_DIR\n", argv[0]);
        return 1;
    }
    const std::string out = argv[2];
    std::filesystem::create_directories(out);
    // A probe from a file would be hdr::pipeline::read_light_probe(path)
    // (hdr/pipeline/light_probe.h).
    const hdr::render::LightProbe probe = hdr::render::builtin_sky();

    const Eigen::Vector3f up(0, 1, 0), forward(0, 0, -1), down(0, -1, 0);
    for (const auto& [name, d] : {std::pair{"up", up}, {"forward", forward}, {"down", down}}) {
        std::array<float, 3> L = probe.eval(d);
        std::printf("radiance from %-7s (%.3f, %.3f, %.3f), pdf %.4f /sr\n",
                    name,
                    L[0],
                    L[1],
                    L[2],
                    probe.pdf(d));
    }

    // Monte Carlo estimate of the mean radiance by importance sampling: E[L / (4 pi pdf)].
    hdr::Rng rng(7);
    double estimate = 0.0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        hdr::render::LightProbe::Sample s = probe.sample(rng.uniform_float(), rng.uniform_float());
        estimate += s.radiance[1] / (4.0 * M_PI * s.pdf) / n;
    }
    const double exact = probe.mean_radiance()[1];
    std::printf("mean green radiance: exact %.5f, importance-sampled %.5f\n", exact, estimate);

    // Remap to an angular map (Debevec's gallery format) and save it.
    hdr::Result<hdr::Image> angular =
        hdr::render::convert_probe(probe.image(),
                                   hdr::render::ProbeMapping::kLatLong,
                                   hdr::render::ProbeMapping::kAngular,
                                   256);
    if (!angular.ok()) {
        std::fprintf(stderr, "%s\n", angular.error().message.c_str());
        return 3;
    }
    if (auto w = hdr::io::write_image(out + "/sky_angular.hdr", *angular); !w.ok()) {
        std::fprintf(stderr, "%s\n", w.error().message.c_str());
        return 2;
    }
    return std::abs(estimate - exact) < 0.02 * exact ? 0 : 3;
}
