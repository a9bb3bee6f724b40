// SPDX-License-Identifier: MIT
#include "hdr/io/stack_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>

#include "hdr/io/atomic_file.h"
#include "hdr/io/exif.h"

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

std::string lower_extension(const std::string& p) {
    std::string ext = std::filesystem::path(p).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    return ext;
}

bool is_stack_name(const std::string& p) {
    const std::string ext = lower_extension(p);
    return ext == ".txt" || ext == ".stack" || ext == ".hdrgen";
}

/// "Not recorded" in an optional column (as in ../shared/data/stacks/stlouis_arch/times.txt).
bool is_unknown(std::string f) {
    std::transform(f.begin(), f.end(), f.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    return f == "unknown" || f == "-" || f == "?" || f == "n/a" || f == "na";
}

/// A positive finite number (f-numbers, ISO, inverse times), whole field.
std::optional<double> positive_number(const std::string& f) {
    char* end = nullptr;
    const double v = std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size() || !std::isfinite(v) || !(v > 0.0)) {
        return std::nullopt;
    }
    return v;
}

/// One optional column (F_NUMBER or ISO) of a stack file: recorded on every line, or on none.
struct Column {
    const char* what;
    int known_line = 0;    ///< first line with a value
    int unknown_line = 0;  ///< first line without one

    Result<void> check(const std::string& name) const {
        if (known_line != 0 && unknown_line != 0) {
            return make_error(ErrorCode::kCorruptData,
                              name + ":" + std::to_string(unknown_line),
                              std::string("no ") + what + ", but line " +
                                  std::to_string(known_line) +
                                  " has one (give it on every line, or on none)");
        }
        return {};
    }
};

std::string directory_of(const std::string& path) {
    return std::filesystem::path(path).parent_path().string();
}

}  // namespace

Result<std::vector<StackEntry>> parse_stack(std::string_view text,
                                            const std::string& name,
                                            const std::string& base_dir) {
    std::vector<StackEntry> entries;
    size_t fields = 0;  // the first line's count: every line has the same
    const bool named_hdrgen = lower_extension(name) == ".hdrgen";
    Column f_column{"F_NUMBER"};
    Column iso_column{"ISO"};
    auto parse_line = [&](int line_no, const std::vector<std::string>& f) -> Result<void> {
        const std::string where = name + ":" + std::to_string(line_no);
        auto bad = [&](const std::string& why) {
            return make_error(ErrorCode::kCorruptData, where, why);
        };
        if (fields == 0) {
            fields = f.size();
        }
        const bool hdrgen = named_hdrgen || fields == 5;
        const std::string got =
            ", got " + std::to_string(f.size()) + (f.size() == 1 ? " field" : " fields");
        if (hdrgen && f.size() != 5) {
            return bad("expected 'IMAGE INVERSE_SECONDS F_NUMBER ISO ND' (hdrgen)" + got);
        }
        if (!hdrgen && (f.size() < 2 || f.size() > 4)) {
            return bad("expected 'IMAGE SECONDS [F_NUMBER [ISO]]'" + got);
        }
        if (f.size() != fields) {
            return bad(std::to_string(f.size()) + " fields, but the first line has " +
                       std::to_string(fields));
        }
        StackEntry e{resolve(f[0], base_dir), 0.0, std::nullopt, std::nullopt, line_no};
        if (hdrgen) {
            const std::optional<double> inverse = positive_number(f[1]);
            if (!inverse) {
                return bad("bad inverse exposure time '" + f[1] +
                           "' (hdrgen files give 1/seconds, e.g. 250 for 1/250 s)");
            }
            e.seconds = 1.0 / *inverse;
            char* end = nullptr;
            const double nd = std::strtod(f[4].c_str(), &end);
            if (end == f[4].c_str() || *end != '\0' || nd != 0.0) {
                return bad("neutral-density field '" + f[4] +
                           "' is not 0 (ND filters are not supported: fold them into the "
                           "time)");
            }
        } else {
            Result<double> t = parse_seconds(f[1]);
            if (!t.ok()) {
                return Error{ErrorCode::kCorruptData, where + ": " + t.error().message};
            }
            e.seconds = *t;
        }
        auto optional_column = [&](size_t i, Column* col, std::optional<double>* out) {
            if (i >= f.size()) {
                return Result<void>{};
            }
            if (is_unknown(f[i])) {
                col->unknown_line = col->unknown_line == 0 ? line_no : col->unknown_line;
                return Result<void>{};
            }
            *out = positive_number(f[i]);
            if (!*out) {
                return Result<void>(bad(std::string("bad ") + col->what + " '" + f[i] + "'"));
            }
            col->known_line = col->known_line == 0 ? line_no : col->known_line;
            return Result<void>{};
        };
        HDR_RETURN_IF_ERROR(optional_column(2, &f_column, &e.f_number));
        HDR_RETURN_IF_ERROR(optional_column(3, &iso_column, &e.iso));
        entries.push_back(std::move(e));
        return {};
    };
    HDR_RETURN_IF_ERROR(for_each_line(text, name, parse_line));
    if (entries.empty()) {
        return make_error(ErrorCode::kCorruptData, name, "no images listed");
    }
    HDR_RETURN_IF_ERROR(f_column.check(name));
    HDR_RETURN_IF_ERROR(iso_column.check(name));
    return entries;
}

Result<std::vector<StackEntry>> read_stack_file(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string text, read_file(path));
    HDR_ASSIGN_OR_RETURN(std::vector<StackEntry> entries,
                         parse_stack(text, path, directory_of(path)));
    // Missing images are reported here, with the line that names them, rather than later by
    // the reader with a resolved path the user never typed.
    for (const StackEntry& e : entries) {
        std::error_code ec;
        if (!std::filesystem::exists(e.image, ec)) {
            const std::string typed = std::filesystem::path(e.image).filename().string();
            return make_error(ErrorCode::kIoError,
                              path + ":" + std::to_string(e.line),
                              typed + ": no such file (looked for " + e.image + ")");
        }
    }
    return entries;
}

std::vector<ExposureInfo> stack_exposure_infos(std::span<const StackEntry> entries) {
    std::vector<ExposureInfo> infos;
    infos.reserve(entries.size());
    for (const StackEntry& e : entries) {
        ExposureInfo info;
        info.exposure_time = e.seconds;
        info.f_number = e.f_number;
        info.iso = e.iso;
        infos.push_back(info);
    }
    return infos;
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
