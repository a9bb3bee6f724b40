// SPDX-License-Identifier: MIT
#include "hdr/response/sample_selection.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "hdr/core/rng.h"

namespace hdr::response {
namespace {

int reference_frame(std::span<const double> exposure_values) {
    std::vector<int> order(exposure_values.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return exposure_values[static_cast<size_t>(a)] < exposure_values[static_cast<size_t>(b)];
    });
    return order[order.size() / 2];
}

// Candidates examined per requested sample (see step 1).
constexpr double kCandidatesPerSample = 16.0;

// Largest 3×3 neighbourhood range (max − min) over channels at (x, y), in code values, with
// the border replicated. Evaluated only at the candidates (a few per sample), so a direct loop
// beats a whole-image morphology pass (cv::dilate/erode took ~200 ms on a 512×768 frame).
uint16_t local_range(const CodeView& f, int x, int y) {
    uint16_t r = 0;
    for (int c = 0; c < f.channels; ++c) {
        uint16_t hi = 0;
        uint16_t lo = 65535;
        for (int dy = -1; dy <= 1; ++dy) {
            const int yy = std::clamp(y + dy, 0, f.height - 1);
            for (int dx = -1; dx <= 1; ++dx) {
                const int xx = std::clamp(x + dx, 0, f.width - 1);
                const uint16_t v = f.at(xx, yy, c);
                hi = std::max(hi, v);
                lo = std::min(lo, v);
            }
        }
        r = std::max(r, static_cast<uint16_t>(hi - lo));
    }
    return r;
}

SamplePixel to_pixel(uint32_t p, int width) {
    return SamplePixel{static_cast<int>(p % static_cast<uint32_t>(width)),
                       static_cast<int>(p / static_cast<uint32_t>(width))};
}

/// local_range at pixel index p = y·width + x.
uint16_t local_range_at(const CodeView& f, uint32_t p) {
    const SamplePixel px = to_pixel(p, f.width);
    return local_range(f, px.x, px.y);
}

/// Step 1: the pixels (index y·width + x) of a lattice that some frame sees with no channel
/// clipped, and their brightness-rank key (the sum of their codes over frames and channels).
struct Candidates {
    std::vector<uint32_t> pixel;
    std::vector<uint32_t> key;
};

Candidates find_candidates(std::span<const CodeView> frames, int count, uint64_t seed) {
    const CodeView& f0 = frames[0];
    const int ch = f0.channels;
    const int zmax = f0.levels() - 1;
    // A regular lattice (seeded offset) with about kCandidatesPerSample pixels per requested
    // sample: plenty of choice for the bins and the smoothness preference, at a cost
    // independent of the image size (a 12 MP stack would otherwise take ~1 s here).
    const double density = static_cast<double>(f0.pixel_count()) / (kCandidatesPerSample * count);
    const int step = std::max(1, static_cast<int>(std::floor(std::sqrt(density))));
    Rng lattice_rng(seed, 0x5eed);
    const int ox = static_cast<int>(lattice_rng.uniform_u32(static_cast<uint32_t>(step)));
    const int oy = static_cast<int>(lattice_rng.uniform_u32(static_cast<uint32_t>(step)));
    Candidates out;
    for (int y = oy; y < f0.height; y += step) {
        for (int x = ox; x < f0.width; x += step) {
            const size_t p = static_cast<size_t>(y) * f0.width + x;
            bool some_frame_unclipped = false;
            uint32_t sum = 0;
            for (const CodeView& f : frames) {
                const size_t i = p * static_cast<size_t>(ch);
                bool unclipped = true;
                for (int c = 0; c < ch; ++c) {
                    const int z = f.codes8 ? f.codes8[i + c] : f.codes16[i + c];
                    sum += static_cast<uint32_t>(z);
                    unclipped = unclipped && z > 0 && z < zmax;
                }
                some_frame_unclipped = some_frame_unclipped || unclipped;
            }
            if (some_frame_unclipped) {
                out.pixel.push_back(static_cast<uint32_t>(p));
                out.key.push_back(sum);
            }
        }
    }
    return out;
}

/// Step 2: the candidates in `bins` brightness-rank bins of equal key range.
std::vector<std::vector<uint32_t>> bin_by_brightness(const Candidates& candidates, size_t bins) {
    const uint32_t kmin = *std::min_element(candidates.key.begin(), candidates.key.end());
    const uint32_t kmax = *std::max_element(candidates.key.begin(), candidates.key.end());
    const double span = static_cast<double>(kmax - kmin) + 1.0;
    std::vector<std::vector<uint32_t>> members(bins);
    for (size_t i = 0; i < candidates.pixel.size(); ++i) {
        const auto b =
            static_cast<size_t>((candidates.key[i] - kmin) / span * static_cast<double>(bins));
        members[std::min(b, bins - 1)].push_back(candidates.pixel[i]);
    }
    return members;
}

/// Step 2's quotas, by water-filling: `total` shared equally over the bins, and what a bin
/// cannot use goes to the others. No quota exceeds its bin's size.
std::vector<size_t> fill_quotas(const std::vector<std::vector<uint32_t>>& members, size_t total) {
    const size_t bins = members.size();
    std::vector<size_t> quota(bins, 0);
    size_t remaining = total;
    for (;;) {
        size_t open = 0;
        for (size_t b = 0; b < bins; ++b) {
            open += quota[b] < members[b].size() ? 1 : 0;
        }
        if (remaining == 0 || open == 0) {
            break;
        }
        const size_t share = std::max<size_t>(1, remaining / open);
        for (size_t b = 0; b < bins && remaining > 0; ++b) {
            const size_t take = std::min({share, members[b].size() - quota[b], remaining});
            quota[b] += take;
            remaining -= take;
        }
    }
    return quota;
}

/// Step 3 for one bin: its members split into smooth and rough by their local range in the
/// reference frame. Smooth: within the absolute cap (max_local_range of the code range) and
/// not among the `reject_fraction` roughest of the bin. Judging per bin keeps every tone
/// represented: a global threshold rejects most of a high-contrast scene's bright, small
/// features (74 % of the Grace probe at a fixed 8 %), and the narrow tonal mix left biases
/// the fit more than the misalignment it avoids.
void split_by_roughness(const std::vector<uint32_t>& members,
                        const CodeView& ref,
                        const SampleSelectionParams& params,
                        std::vector<uint32_t>& smooth,
                        std::vector<uint32_t>& rough) {
    std::vector<uint16_t> ranges(members.size());
    for (size_t i = 0; i < members.size(); ++i) {
        ranges[i] = local_range_at(ref, members[i]);
    }
    const std::vector<uint16_t> by_member = ranges;
    const auto k = static_cast<size_t>((1.0 - params.reject_fraction) *
                                       static_cast<double>(members.size() - 1));
    std::nth_element(ranges.begin(), ranges.begin() + static_cast<std::ptrdiff_t>(k), ranges.end());
    const double cap = params.max_local_range * (ref.levels() - 1);
    const double limit = std::min(cap, static_cast<double>(ranges[k]));
    for (size_t i = 0; i < members.size(); ++i) {
        (by_member[i] <= limit ? smooth : rough).push_back(members[i]);
    }
}

/// Step 4 for one bin: up to `quota` of its smooth pixels, shuffled with `rng` and then drawn
/// round-robin over the grid × grid cells of the image (a counting sort by "how many earlier
/// pixels share my cell", capped at the quota), so that they spread over the image.
std::vector<uint32_t> spread_over_grid(
    std::vector<uint32_t> smooth, size_t quota, Rng& rng, int grid, int width, int height) {
    for (size_t i = smooth.size(); i > 1; --i) {
        std::swap(smooth[i - 1], smooth[rng.uniform_u32(static_cast<uint32_t>(i))]);
    }
    std::vector<uint32_t> seen(static_cast<size_t>(grid) * grid, 0u);
    std::vector<std::vector<uint32_t>> by_round(quota);
    for (uint32_t p : smooth) {
        const SamplePixel px = to_pixel(p, width);
        const size_t cell = static_cast<size_t>(px.y * grid / height) * grid + px.x * grid / width;
        const uint32_t round = seen[cell]++;
        if (round < quota) {
            by_round[round].push_back(p);
        }
    }
    std::vector<uint32_t> out;
    for (size_t r = 0; r < quota && out.size() < quota; ++r) {
        for (uint32_t p : by_round[r]) {
            if (out.size() == quota) {
                break;
            }
            out.push_back(p);
        }
    }
    return out;
}

/// Steps 3–4 for one brightness bin: appends `quota` of its members to `out`, smooth ones
/// spread over the image first, then rough ones, smoothest first, if the smooth ones cannot
/// fill the quota (so that small bright features still get samples).
void sample_bin(const std::vector<uint32_t>& members,
                size_t quota,
                uint64_t bin,
                const CodeView& ref,
                const SampleSelectionParams& params,
                std::vector<SamplePixel>& out,
                SampleSelectionReport& report) {
    std::vector<uint32_t> smooth;
    std::vector<uint32_t> rough;
    split_by_roughness(members, ref, params, smooth, rough);
    report.rejected_gradient += rough.size();
    Rng rng(params.seed, bin);
    const std::vector<uint32_t> picked =
        spread_over_grid(std::move(smooth), quota, rng, params.grid, ref.width, ref.height);
    for (uint32_t p : picked) {
        out.push_back(to_pixel(p, ref.width));
    }
    size_t taken = picked.size();
    if (taken < quota) {
        std::stable_sort(rough.begin(), rough.end(), [&](uint32_t a, uint32_t c) {
            return local_range_at(ref, a) < local_range_at(ref, c);
        });
        for (size_t i = 0; i < rough.size() && taken < quota; ++i, ++taken) {
            out.push_back(to_pixel(rough[i], ref.width));
            ++report.rough_used;
        }
    }
}

}  // namespace

Result<void> SampleSelectionParams::validate() const {
    if (count < 1) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "sample count must be >= 1, got " + std::to_string(count));
    }
    if (!(max_local_range > 0.0 && max_local_range <= 1.0)) {
        return make_error(
            ErrorCode::kInvalidArgument,
            "",
            "max_local_range must be in (0, 1], got " + std::to_string(max_local_range));
    }
    if (!(reject_fraction >= 0.0 && reject_fraction < 1.0)) {
        return make_error(
            ErrorCode::kInvalidArgument,
            "",
            "reject_fraction must be in [0, 1), got " + std::to_string(reject_fraction));
    }
    if (brightness_bins < 1 || grid < 1) {
        return make_error(ErrorCode::kInvalidArgument, "", "brightness_bins and grid must be >= 1");
    }
    return {};
}

std::string SampleSelectionReport::to_string() const {
    std::ostringstream s;
    s << "candidates " << candidates << ", rejected by gradient " << rejected_gradient
      << ", rough used " << rough_used << ", reference frame " << reference_frame;
    return s.str();
}

std::vector<SamplePixel> select_samples(std::span<const CodeImage> frames,
                                        std::span<const double> exposure_values,
                                        const SampleSelectionParams& params,
                                        SampleSelectionReport* report) {
    std::vector<CodeView> views;
    views.reserve(frames.size());
    for (const CodeImage& f : frames) {
        views.push_back(CodeView::of(f));
    }
    return select_samples(std::span<const CodeView>(views), exposure_values, params, report);
}

std::vector<SamplePixel> select_samples(std::span<const CodeView> frames,
                                        std::span<const double> exposure_values,
                                        const SampleSelectionParams& params,
                                        SampleSelectionReport* report) {
    HDR_CHECK(!frames.empty() && frames.size() == exposure_values.size());
    HDR_CHECK(params.validate().ok()) << params.validate().error();
    const CodeView& f0 = frames[0];
    for (const CodeView& f : frames) {
        HDR_CHECK(f.width == f0.width && f.height == f0.height && f.channels == f0.channels &&
                  f.bits == f0.bits && f.size == f.pixel_count() * f.channels &&
                  (f.size == 0 || f.codes8 != nullptr || f.codes16 != nullptr));
    }
    SampleSelectionReport rep;
    rep.reference_frame = reference_frame(exposure_values);
    const Candidates candidates = find_candidates(frames, params.count, params.seed);
    rep.candidates = candidates.pixel.size();
    std::vector<SamplePixel> out;
    if (!candidates.pixel.empty()) {
        const std::vector<std::vector<uint32_t>> members =
            bin_by_brightness(candidates, static_cast<size_t>(params.brightness_bins));
        const std::vector<size_t> quota = fill_quotas(
            members, std::min(candidates.pixel.size(), static_cast<size_t>(params.count)));
        const CodeView& ref = frames[static_cast<size_t>(rep.reference_frame)];
        out.reserve(static_cast<size_t>(params.count));
        for (size_t b = 0; b < members.size(); ++b) {
            if (quota[b] > 0) {
                sample_bin(members[b], quota[b], b, ref, params, out, rep);
            }
        }
        std::sort(out.begin(), out.end(), [](const SamplePixel& a, const SamplePixel& b) {
            return a.y != b.y ? a.y < b.y : a.x < b.x;
        });
    }
    if (report) {
        *report = rep;
    }
    return out;
}

}  // namespace hdr::response
