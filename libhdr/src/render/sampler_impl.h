// SPDX-License-Identifier: MIT
#pragma once

// The per-pixel low-discrepancy numbers of the BSSRDF mode's first vertex (private; used by
// render() and tested in tests/render/bssrdf_sampler_test.cpp).

#include <array>
#include <cstdint>

#include "path_tracer_impl.h"

namespace hdr::render::detail {

/// The steps of the R_d Kronecker sequence (Roberts 2018, "The unreasonable effectiveness of
/// quasirandom sequences"): α_j = 1/φ^j mod 1 (j = 1..d), φ the positive root of
/// x^(d+1) = x + 1, for d = kBssrdfStrata.
const std::array<double, kBssrdfStrata>& kronecker_steps();

/// One pixel's sequence: point m is u_j = (o_j + m α_j) mod 1 with a random offset o_j per pixel
/// and seed (Cranley–Patterson rotation), so every point is uniform in [0, 1)^d on its own (the
/// estimator stays unbiased), the offsets of two seeds are independent (so are their
/// renders), and any run of consecutive points covers the cube evenly. Entry point j of
/// camera sample s takes point s · probes + j: the pixel's entry points, over all its samples,
/// are one sequence. Addressed by the sample index alone (partial renders and noise-target
/// batches need no total count, which a permuted or padded Sobol sampler would).
class BssrdfSequence {
public:
    /// The offsets from the pixel's seed hash (renderer.cpp's pixel_seed).
    explicit BssrdfSequence(uint64_t pixel_seed);

    /// The numbers of camera sample `index`: `probes` × kBssrdfStrata floats in [0, 1) into
    /// `out`, kBssrdfStrata per entry point.
    void fill(uint64_t index, int probes, float* out) const;

    const std::array<double, kBssrdfStrata>& offsets() const { return offset_; }

private:
    std::array<double, kBssrdfStrata> offset_{};
};

}  // namespace hdr::render::detail
