// SPDX-License-Identifier: MIT
// Sample counts in image metadata and the exact combination of partial renders
// (hdr/render/renderer.h).
#include <cstdlib>
#include <string>
#include <vector>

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
        if (parts[i].width() != parts[0].width() || parts[i].height() != parts[0].height() ||
            parts[i].channels() != parts[0].channels()) {
            return make_error(
                ErrorCode::kInvalidData, name(i), "size or channels differ from " + name(0));
        }
        counts.push_back(static_cast<double>(*n));
    }
    double total = 0;
    for (double c : counts) {
        total += c;
    }
    const size_t n = parts[0].data().size();
    std::vector<double> acc(n, 0.0);
    for (size_t i = 0; i < parts.size(); ++i) {
        auto d = parts[i].data();
        for (size_t k = 0; k < n; ++k) {
            acc[k] += counts[i] * d[k];
        }
    }
    Image out(parts[0].width(), parts[0].height(), parts[0].channels());
    out.metadata() = parts[0].metadata();
    auto od = out.data();
    for (size_t k = 0; k < n; ++k) {
        od[k] = static_cast<float>(acc[k] / total);
    }
    set_sample_count(out.metadata(), static_cast<int64_t>(total));
    return out;
}

}  // namespace hdr::render
