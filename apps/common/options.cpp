// SPDX-License-Identifier: MIT
#include "common/options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "hdr/core/format.h"

namespace hdr::cli {

CLI::Option* add_threads_option(CLI::App& app, int* threads) {
    return app
        .add_option("--threads", *threads, "worker threads (0: all cores; capped at the hardware)")
        ->check(at_least(0));
}

CLI::Option* add_quiet_flag(CLI::App& app, bool* quiet) {
    return app.add_flag("-q,--quiet", *quiet, "no progress or notes on stderr");
}

namespace {

// A validator of a numeric option: `ok` says whether v is allowed, `rule` the requirement
// ("must be >= 0"), `desc` the help text.
CLI::Validator numeric(bool (*ok)(double, double, double),
                       double lo,
                       double hi,
                       const std::string& rule,
                       const std::string& desc) {
    return CLI::Validator(
        [ok, lo, hi, rule](std::string& input) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(input.c_str(), &end);
            if (input.empty() || end == input.c_str() || *end != '\0' || std::isnan(v)) {
                return "'" + input + "' is not a number";
            }
            return ok(v, lo, hi) ? std::string() : rule + ", got " + input;
        },
        desc);
}

}  // namespace

CLI::Validator in_range(double lo, double hi) {
    const std::string range = "[" + format_number(lo) + ", " + format_number(hi) + "]";
    return numeric([](double v, double a, double b) { return v >= a && v <= b; },
                   lo,
                   hi,
                   "must be in " + range,
                   "in " + range);
}

CLI::Validator at_least(double lo) {
    return numeric([](double v, double a, double) { return v >= a; },
                   lo,
                   0.0,
                   "must be >= " + format_number(lo),
                   lo == 0.0 ? "NONNEGATIVE" : ">= " + format_number(lo));
}

CLI::Validator greater_than(double lo) {
    return numeric([](double v, double a, double) { return v > a; },
                   lo,
                   0.0,
                   "must be > " + format_number(lo),
                   lo == 0.0 ? "POSITIVE" : "> " + format_number(lo));
}

std::vector<std::string> given(const CLI::App& app, const std::vector<std::string_view>& names) {
    std::vector<std::string> out;
    for (std::string_view n : names) {
        const CLI::Option* opt = app.get_option_no_throw(std::string(n));
        if (opt != nullptr && opt->count() > 0) {
            out.emplace_back(n);
        }
    }
    return out;
}

Result<void> refuse_given(const CLI::App& app,
                          const std::vector<std::string_view>& names,
                          const std::string& context) {
    const std::vector<std::string> g = given(app, names);
    if (g.empty()) {
        return {};
    }
    std::string list;
    for (size_t i = 0; i < g.size(); ++i) {
        list += (i == 0 ? "" : i + 1 == g.size() ? " and " : ", ") + g[i];
    }
    return make_error(ErrorCode::kInvalidArgument,
                      "",
                      list + (g.size() == 1 ? " does" : " do") + " not apply " + context);
}

int edit_distance(std::string_view a, std::string_view b) {
    std::vector<int> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) {
        row[j] = static_cast<int>(j);
    }
    for (size_t i = 1; i <= a.size(); ++i) {
        int diag = row[0];
        row[0] = static_cast<int>(i);
        for (size_t j = 1; j <= b.size(); ++j) {
            const int up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1 : 0)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::optional<std::string> closest_option(const CLI::App& app, std::string_view arg) {
    std::string_view word = arg.substr(0, arg.find('='));
    const bool is_long = word.rfind("--", 0) == 0;
    if (!is_long && word.rfind('-', 0) != 0) {
        return std::nullopt;
    }
    std::optional<std::string> best;
    int best_d = 3;  // a typo: at most 2 edits
    for (const CLI::Option* opt : app.get_options()) {
        std::vector<std::string> names;
        for (const std::string& l : opt->get_lnames()) {
            names.push_back("--" + l);
        }
        for (const std::string& s : opt->get_snames()) {
            names.push_back("-" + s);
        }
        for (const std::string& n : names) {
            // Compare without the dashes, so "-threads" still finds "--threads".
            std::string_view bare = std::string_view(n).substr(n.rfind("--", 0) == 0 ? 2 : 1);
            std::string_view w = word.substr(is_long ? 2 : 1);
            const int d = edit_distance(w, bare);
            if (d < best_d && 2 * d < static_cast<int>(bare.size())) {
                best_d = d;
                best = n;
            }
        }
    }
    return best;
}

Result<void> check_distinct_files(const std::vector<std::string>& paths, const std::string& what) {
    namespace fs = std::filesystem;
    auto same = [](const std::string& a, const std::string& b) {
        std::error_code ec;
        if (fs::exists(a, ec) && fs::exists(b, ec)) {
            return fs::equivalent(a, b, ec);  // also hard and symbolic links to one file
        }
        return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
    };
    for (size_t i = 0; i < paths.size(); ++i) {
        for (size_t j = i + 1; j < paths.size(); ++j) {
            if (same(paths[i], paths[j])) {
                const std::string as =
                    paths[i] == paths[j] ? "twice" : "twice (also as " + paths[j] + ")";
                return make_error(ErrorCode::kInvalidArgument,
                                  paths[i],
                                  "given " + as + " in " + what + " (positions " +
                                      std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                      "); each file may appear once");
            }
        }
    }
    return {};
}

namespace {

const char* extension_of(io::FileFormat f) {
    switch (f) {
        case io::FileFormat::kRgbe:
            return ".hdr";
        case io::FileFormat::kExr:
            return ".exr";
        case io::FileFormat::kPfm:
            return ".pfm";
        case io::FileFormat::kPng:
            return ".png";
        case io::FileFormat::kJpeg:
            return ".jpg";
        case io::FileFormat::kTiff:
            return ".tif";
    }
    return "?";
}

}  // namespace

Result<io::FileFormat> check_output_extension(const std::string& path,
                                              std::initializer_list<io::FileFormat> allowed) {
    Result<io::FileFormat> f = io::format_from_extension(path);
    if (f.ok() && std::find(allowed.begin(), allowed.end(), *f) != allowed.end()) {
        return *f;
    }
    std::string list;
    size_t i = 0;
    for (io::FileFormat a : allowed) {
        list += (i == 0                    ? ""
                 : i + 1 == allowed.size() ? " or "
                                           : ", ") +
                std::string(extension_of(a));
        ++i;
    }
    return make_error(ErrorCode::kInvalidArgument,
                      path,
                      std::string(f.ok() ? "output cannot be " + std::string(io::to_string(*f))
                                         : "unknown output extension") +
                          " (use " + list + ")");
}

}  // namespace hdr::cli
