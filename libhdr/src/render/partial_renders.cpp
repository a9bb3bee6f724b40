// SPDX-License-Identifier: MIT
// Sample counts in image metadata and the exact combination of partial renders
// (hdr/render/renderer.h).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hdr/core/format.h"
#include "hdr/render/renderer.h"

namespace hdr::render {

void set_sample_count(Metadata& m, int64_t n) {
    m.set(kMetaSampleCount, std::to_string(n));
    auto lines = m.find_all(kMetaHeaderLine);
    m.erase(kMetaHeaderLine);
    for (const std::string& l : lines) {
        if (l.rfind("SAMPLE_COUNT=", 0) != 0) {
            m.add(kMetaHeaderLine, l);
        }
    }
    m.add(kMetaHeaderLine, "SAMPLE_COUNT=" + std::to_string(n));
}

std::optional<int64_t> sample_count(const Metadata& m) {
    auto parse = [](const std::string& s) -> std::optional<int64_t> {
        char* end = nullptr;
        long long v = std::strtoll(s.c_str(), &end, 10);
        if (s.empty() || end == s.c_str() || *end != '\0' || v <= 0) {
            return std::nullopt;
        }
        return static_cast<int64_t>(v);
    };
    if (const std::string* v = m.find(kMetaSampleCount)) {
        return parse(*v);
    }
    for (const std::string& l : m.find_all(kMetaHeaderLine)) {
        if (l.rfind("SAMPLE_COUNT=", 0) == 0) {
            return parse(l.substr(13));
        }
    }
    return std::nullopt;
}

namespace {

constexpr std::string_view kSceneLine = "RENDER_SCENE=";
constexpr std::string_view kSamplesLine = "RENDER_SAMPLES=";

bool starts_with(const std::string& s, std::string_view prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
}

std::string to_text(const SampleRange& r) {
    return std::to_string(r.seed) + ":" + std::to_string(r.first) + "+" + std::to_string(r.count);
}

// "seed:first+count,..." -> ranges; nullopt when any item does not parse.
std::optional<std::vector<SampleRange>> parse_ranges(const std::string& text) {
    std::vector<SampleRange> out;
    size_t pos = 0;
    while (pos <= text.size()) {
        const size_t end = std::min(text.find(',', pos), text.size());
        const std::string item = text.substr(pos, end - pos);
        unsigned long long seed = 0;
        long long first = 0, count = 0;
        int used = 0;
        if (std::sscanf(item.c_str(), "%llu:%lld+%lld%n", &seed, &first, &count, &used) != 3 ||
            used != static_cast<int>(item.size()) || first < 0 || count < 1) {
            return std::nullopt;
        }
        out.push_back({seed, first, count});
        pos = end + 1;
    }
    return out;
}

// The samples of both ranges, if they share any: same seed, overlapping index ranges.
std::optional<SampleRange> overlap(const SampleRange& a, const SampleRange& b) {
    const int64_t lo = std::max(a.first, b.first);
    const int64_t hi = std::min(a.first + a.count, b.first + b.count);
    if (a.seed != b.seed || lo >= hi) {
        return std::nullopt;
    }
    return SampleRange{a.seed, lo, hi - lo};
}

// The parts' provenance must agree (one scene, no sample twice) before they are averaged;
// returns the combination's provenance, or nullopt when no part has any.
Result<std::optional<RenderProvenance>> combined_provenance(
    std::span<const Image> parts, const std::function<std::string(size_t)>& name) {
    std::vector<std::optional<RenderProvenance>> prov;
    for (const Image& p : parts) {
        prov.push_back(render_provenance(p.metadata()));
    }
    size_t with = parts.size();
    for (size_t i = 0; i < parts.size(); ++i) {
        if (prov[i]) {
            with = i;
            break;
        }
    }
    if (with == parts.size()) {
        return std::optional<RenderProvenance>{};
    }
    RenderProvenance out{prov[with]->scene, {}};
    std::vector<std::pair<SampleRange, size_t>> seen;  // range, part
    for (size_t i = 0; i < parts.size(); ++i) {
        if (!prov[i]) {
            return make_error(ErrorCode::kInvalidData,
                              name(i),
                              "records no render settings (" + std::string(kSamplesLine) +
                                  "), unlike " + name(with) +
                                  ": cannot tell whether they are parts of one render");
        }
        int64_t in_ranges = 0;
        for (const SampleRange& r : prov[i]->samples) {
            in_ranges += r.count;
        }
        if (in_ranges != sample_count(parts[i].metadata())) {
            return make_error(ErrorCode::kInvalidData,
                              name(i),
                              "its sample count differs from its recorded sample ranges (" +
                                  std::string(kSamplesLine) + ")");
        }
        if (prov[i]->scene != out.scene) {
            return make_error(ErrorCode::kInvalidData,
                              name(i),
                              "is a render of '" + prov[i]->scene + "', but " + name(with) +
                                  " of '" + out.scene + "': parts of different scenes");
        }
        for (const SampleRange& r : prov[i]->samples) {
            for (const auto& [other, j] : seen) {
                if (std::optional<SampleRange> o = overlap(r, other)) {
                    const std::string both =
                        j == i ? name(i) + " holds" : name(j) + " and " + name(i) + " hold";
                    return make_error(ErrorCode::kInvalidData,
                                      name(i),
                                      both + " the same samples " + std::to_string(o->first) +
                                          ".." + std::to_string(o->first + o->count - 1) +
                                          " of seed " + std::to_string(o->seed) +
                                          " (combining would count them twice)");
                }
            }
            seen.emplace_back(r, i);
            out.samples.push_back(r);
        }
    }
    return std::optional<RenderProvenance>{std::move(out)};
}

}  // namespace

void set_render_provenance(Metadata& m, const RenderProvenance& p) {
    auto lines = m.find_all(kMetaHeaderLine);
    m.erase(kMetaHeaderLine);
    for (const std::string& l : lines) {
        if (!starts_with(l, kSceneLine) && !starts_with(l, kSamplesLine)) {
            m.add(kMetaHeaderLine, l);
        }
    }
    if (!p.scene.empty()) {
        m.add(kMetaHeaderLine, std::string(kSceneLine) + p.scene);
    }
    std::string ranges;
    for (const SampleRange& r : p.samples) {
        if (!ranges.empty()) {
            ranges += ',';
        }
        ranges += to_text(r);
    }
    if (!ranges.empty()) {
        m.add(kMetaHeaderLine, std::string(kSamplesLine) + ranges);
    }
}

std::optional<RenderProvenance> render_provenance(const Metadata& m) {
    RenderProvenance p;
    bool have_samples = false;
    for (const std::string& l : m.find_all(kMetaHeaderLine)) {
        if (starts_with(l, kSceneLine)) {
            p.scene = l.substr(kSceneLine.size());
        } else if (starts_with(l, kSamplesLine)) {
            std::optional<std::vector<SampleRange>> r = parse_ranges(l.substr(kSamplesLine.size()));
            if (!r) {
                return std::nullopt;
            }
            p.samples = std::move(*r);
            have_samples = true;
        }
    }
    if (!have_samples) {
        return std::nullopt;
    }
    return p;
}

Result<Image> combine_partial_renders(std::span<const Image> parts,
                                      std::span<const std::string> names) {
    auto name = [&](size_t i) {
        return i < names.size() ? names[i] : "part " + std::to_string(i + 1);
    };
    if (parts.empty()) {
        return make_error(ErrorCode::kInvalidArgument, "combine", "no partial renders given");
    }
    std::vector<double> counts;
    for (size_t i = 0; i < parts.size(); ++i) {
        auto n = sample_count(parts[i].metadata());
        if (!n) {
            return make_error(ErrorCode::kInvalidData,
                              name(i),
                              "no positive integer sample count in its metadata (" +
                                  std::string(kMetaSampleCount) + ")");
        }
        for (const std::string& l : parts[i].metadata().find_all(kMetaHeaderLine)) {
            if (l.rfind("NOISE_TARGET=", 0) == 0) {
                return make_error(ErrorCode::kInvalidData,
                                  name(i),
                                  "was rendered to a noise target (" + l +
                                      "): its pixels hold different sample counts, which a "
                                      "combination cannot weight");
            }
        }
        if (parts[i].width() != parts[0].width() || parts[i].height() != parts[0].height() ||
            parts[i].channels() != parts[0].channels()) {
            return make_error(
                ErrorCode::kInvalidData, name(i), "size or channels differ from " + name(0));
        }
        counts.push_back(static_cast<double>(*n));
    }
    HDR_ASSIGN_OR_RETURN(const std::optional<RenderProvenance> provenance,
                         combined_provenance(parts, name));
    double total = 0;
    for (double c : counts) {
        total += c;
    }
    const size_t n = parts[0].data().size();
    std::vector<double> acc;
    Image out;
    try {
        acc.assign(n, 0.0);
        out = Image(parts[0].width(), parts[0].height(), parts[0].channels());
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kInvalidArgument,
                          "combine",
                          "cannot allocate the " + std::to_string(parts[0].width()) + "x" +
                              std::to_string(parts[0].height()) + " combination (" +
                              format_bytes(n * (sizeof(double) + sizeof(float))) + ")");
    }
    for (size_t i = 0; i < parts.size(); ++i) {
        auto d = parts[i].data();
        for (size_t k = 0; k < n; ++k) {
            acc[k] += counts[i] * d[k];
        }
    }
    out.metadata() = parts[0].metadata();
    auto od = out.data();
    for (size_t k = 0; k < n; ++k) {
        od[k] = static_cast<float>(acc[k] / total);
    }
    set_sample_count(out.metadata(), static_cast<int64_t>(total));
    if (provenance) {
        set_render_provenance(out.metadata(), *provenance);
    }
    return out;
}

}  // namespace hdr::render
