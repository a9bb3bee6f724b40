// SPDX-License-Identifier: MIT
// libFuzzer target: parse arbitrary text as a diffuse-profile table
// (hdr::render::DiffuseProfile::from_text, what hdr-render --bssrdf-table and its cache read).
// When it parses, the table must answer every query with finite values in their ranges
// (R_d >= 0, pdf >= 0, a sampled radius within [0, max_radius], ρ_d in [0, 1], W >= 0) and
// its to_text must parse back to the same text, byte for byte (%.9g gives back the floats).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hdr/render/bssrdf.h"

#include "fuzz_support.h"

namespace {

void expect_finite_at_least_zero(float v, const char* what) {
    if (!std::isfinite(v) || v < 0.0f) {
        hdr::fuzz::fail(std::string(what) + " is negative or not finite");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto p = hdr::render::DiffuseProfile::from_text(text, "fuzz.txt");
    if (!p.ok()) {
        if (p.error().code != hdr::ErrorCode::kInvalidData) {
            hdr::fuzz::fail("from_text failed with an unexpected code");
        }
        if (p.error().message.find("fuzz.txt") == std::string::npos) {
            hdr::fuzz::fail("from_text's error does not name the file");
        }
        return 0;
    }
    const std::string again = p->to_text();
    auto q = hdr::render::DiffuseProfile::from_text(again, "again.txt");
    if (!q.ok()) {
        hdr::fuzz::fail("to_text's output does not parse: " + q.error().message);
    }
    if (q->to_text() != again) {
        hdr::fuzz::fail("to_text -> from_text -> to_text changed the table");
    }
    for (float lambda : p->lambda_nm()) {
        for (float l : {lambda, lambda + 0.5f}) {
            const float rho = p->total_reflectance(l);
            if (!std::isfinite(rho) || rho < 0.0f || rho > 1.0f) {
                hdr::fuzz::fail("total_reflectance is outside [0, 1]");
            }
            const float reach = p->max_radius(l);
            expect_finite_at_least_zero(reach, "max_radius");
            for (float r : {0.0f, 0.5f * reach, reach}) {
                expect_finite_at_least_zero(p->profile(r, l), "profile");
                expect_finite_at_least_zero(p->pdf(r, l), "pdf");
            }
            for (float mu : {0.0f, 0.5f, 1.0f}) {
                expect_finite_at_least_zero(p->exit_weight(mu, l), "exit_weight");
            }
            if (rho > 0.0f) {
                const float r = p->sample_radius(l, 0.3f, 0.6f, 0.9f);
                if (!std::isfinite(r) || r < 0.0f || r > p->max_radius() * 1.0001f) {
                    hdr::fuzz::fail("sample_radius is outside [0, max_radius]");
                }
            }
        }
    }
    return 0;
}
