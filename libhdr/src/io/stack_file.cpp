// SPDX-License-Identifier: MIT
#include "hdr/io/stack_file.h"

#include <filesystem>
#include <optional>
#include <set>
#include <sstream>

#include <tbb/parallel_for.h>

#include "hdr/io/atomic_file.h"
#include "hdr/io/exif.h"
#include "hdr/io/ldr.h"

namespace hdr::io {
namespace {

/// Splits one line into fields: whitespace-separated, double quotes group (no escapes), '#'
/// outside quotes starts a comment. Returns false on an unterminated quote.
bool split_fields(std::string_view line, std::vector<std::string>* fields) {
    fields->clear();
    size_t i = 0;
    while (i < line.size()) {
        const char ch = line[i];
        if (ch == ' ' || ch == '\t' || ch == '\r') {
            ++i;
        } else if (ch == '#') {
            break;
        } else if (ch == '"') {
            const size_t close = line.find('"', i + 1);
            if (close == std::string_view::npos) {
                return false;
            }
            fields->emplace_back(line.substr(i + 1, close - i - 1));
            i = close + 1;
        } else {
            size_t j = i;
            while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r' &&
                   line[j] != '#') {
                ++j;
            }
            fields->emplace_back(line.substr(i, j - i));
            i = j;
        }
    }
    return true;
}

std::string resolve(const std::string& p, const std::string& base_dir) {
    std::filesystem::path path(p);
    if (path.is_absolute() || base_dir.empty()) {
        return p;
    }
    return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

/// Calls fn(line_no, fields) for each non-empty line; stops at the first error.
template <typename Fn>
Result<void> for_each_line(std::string_view text, const std::string& name, Fn fn) {
    int line_no = 0;
    size_t pos = 0;
    std::vector<std::string> fields;
    while (pos <= text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) {
            end = text.size();
        }
        ++line_no;
        if (!split_fields(text.substr(pos, end - pos), &fields)) {
            return make_error(ErrorCode::kCorruptData,
                              name + ":" + std::to_string(line_no),
                              "unterminated quote");
        }
        if (!fields.empty()) {
            HDR_RETURN_IF_ERROR(fn(line_no, fields));
        }
        pos = end + 1;
    }
    return {};
}

bool is_stack_name(const std::string& p) {
    const std::string ext = std::filesystem::path(p).extension().string();
    return ext == ".txt" || ext == ".stack" || ext == ".TXT";
}

std::string directory_of(const std::string& path) {
    return std::filesystem::path(path).parent_path().string();
}

}  // namespace

Result<std::vector<StackEntry>> parse_stack(std::string_view text,
                                            const std::string& name,
                                            const std::string& base_dir) {
    std::vector<StackEntry> entries;
    auto parse_line = [&](int line_no, const std::vector<std::string>& f) -> Result<void> {
        const std::string where = name + ":" + std::to_string(line_no);
        if (f.size() != 2) {
            return make_error(
                ErrorCode::kCorruptData,
                where,
                "expected 'IMAGE SECONDS', got " + std::to_string(f.size()) + " fields");
        }
        Result<double> t = parse_seconds(f[1]);
        if (!t.ok()) {
            return Error{ErrorCode::kCorruptData, where + ": " + t.error().message};
        }
        entries.push_back({resolve(f[0], base_dir), *t, line_no});
        return {};
    };
    HDR_RETURN_IF_ERROR(for_each_line(text, name, parse_line));
    if (entries.empty()) {
        return make_error(ErrorCode::kCorruptData, name, "no images listed");
    }
    return entries;
}

Result<std::vector<StackEntry>> read_stack_file(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string text, read_file(path));
    return parse_stack(text, path, directory_of(path));
}

Result<std::vector<CodeImage>> read_stack_images(std::span<const std::string> paths) {
    const size_t n = paths.size();
    std::vector<std::optional<Result<CodeImage>>> read(n);
    tbb::parallel_for(size_t{0}, n, [&](size_t k) { read[k].emplace(read_ldr(paths[k])); });
    std::vector<CodeImage> frames;
    frames.reserve(n);
    for (size_t k = 0; k < n; ++k) {
        if (!read[k]->ok()) {
            return read[k]->error();
        }
        frames.push_back(std::move(*read[k]).value());
        const CodeImage& f = frames.back();
        const CodeImage& f0 = frames.front();
        auto mismatch = [&](const std::string& what, const std::string& first) {
            return make_error(
                ErrorCode::kInvalidData, paths[k], what + ", but " + paths[0] + " is " + first);
        };
        if (f.width != f0.width || f.height != f0.height) {
            return mismatch(std::to_string(f.width) + "x" + std::to_string(f.height),
                            std::to_string(f0.width) + "x" + std::to_string(f0.height));
        }
        if (f.channels != f0.channels) {
            return mismatch(std::to_string(f.channels) + " channel(s)",
                            std::to_string(f0.channels));
        }
        if (f.bits != f0.bits) {
            return mismatch(std::to_string(f.bits) + "-bit", std::to_string(f0.bits) + "-bit");
        }
        read[k].reset();
    }
    return frames;
}

Result<std::vector<ManifestEntry>> parse_manifest(std::string_view text,
                                                  const std::string& name,
                                                  const std::string& base_dir) {
    std::vector<ManifestEntry> entries;
    std::set<std::string> outputs;
    auto parse_line = [&](int line_no, const std::vector<std::string>& f) -> Result<void> {
        const std::string where = name + ":" + std::to_string(line_no);
        if (f.size() < 2) {
            return make_error(
                ErrorCode::kCorruptData, where, "expected 'OUTPUT STACKFILE' or 'OUTPUT IMAGE...'");
        }
        ManifestEntry e;
        e.line = line_no;
        e.output = resolve(f[0], base_dir);
        if (!outputs.insert(e.output).second) {
            return make_error(
                ErrorCode::kCorruptData, where, "output '" + f[0] + "' is listed twice");
        }
        for (size_t i = 1; i < f.size(); ++i) {
            if (is_stack_name(f[i])) {
                if (f.size() != 2) {
                    return make_error(
                        ErrorCode::kCorruptData,
                        where,
                        "a stack file ('" + f[i] + "') must be the only input of its line");
                }
                e.stack = resolve(f[i], base_dir);
            } else {
                e.images.push_back(resolve(f[i], base_dir));
            }
        }
        entries.push_back(std::move(e));
        return {};
    };
    HDR_RETURN_IF_ERROR(for_each_line(text, name, parse_line));
    if (entries.empty()) {
        return make_error(ErrorCode::kCorruptData, name, "no stacks listed");
    }
    return entries;
}

Result<std::vector<ManifestEntry>> read_manifest(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string text, read_file(path));
    return parse_manifest(text, path, directory_of(path));
}

Result<Shard> parse_shard(const std::string& text) {
    Shard s;
    char slash = 0;
    std::istringstream in(text);
    if (!(in >> s.index >> slash >> s.count) || slash != '/' || in.peek() != EOF || s.count < 1 ||
        s.index < 0 || s.index >= s.count || text.find(' ') != std::string::npos) {
        return make_error(
            ErrorCode::kInvalidArgument, "", "expected I/N with 0 <= I < N, got '" + text + "'");
    }
    return s;
}

std::vector<ManifestEntry> shard(const std::vector<ManifestEntry>& entries, int index, int count) {
    HDR_CHECK(count >= 1 && index >= 0 && index < count) << index << "/" << count;
    std::vector<ManifestEntry> out;
    for (size_t i = static_cast<size_t>(index); i < entries.size();
         i += static_cast<size_t>(count)) {
        out.push_back(entries[i]);
    }
    return out;
}

}  // namespace hdr::io
