// SPDX-License-Identifier: MIT
#include "common/cli.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "hdr/core/version.h"
#include "hdr/io/stack_file.h"

#include "common/interrupt.h"
#include "common/options.h"
#include "common/outputs.h"

namespace hdr::cli {

int exit_code_for(const Error& e) {
    switch (e.code) {
        case ErrorCode::kInvalidArgument:
            return kExitUsage;
        case ErrorCode::kNotConverged:
            return kExitAlgorithm;
        case ErrorCode::kIoError:
        case ErrorCode::kInvalidData:
        case ErrorCode::kCorruptData:
        case ErrorCode::kUnsupported:
        case ErrorCode::kInternal:
            return kExitInput;
    }
    return kExitInput;
}

int report_error(const std::string& tool, const Error& e) {
    std::cerr << tool << ": error: " << e.message << "\n";
    return exit_code_for(e);
}

void init_app(CLI::App& app, const std::string& tool) {
    app.name(tool);
    app.set_version_flag("--version", std::string(tool) + " (libhdr) " + hdr::version_string());
    app.get_formatter()->column_width(32);
    app.option_defaults()->always_capture_default();
    remove_temporaries_on_signals();  // common/interrupt.h: no temporary left on Ctrl-C
}

namespace {

// CLI11's words for a bad value ("Could not convert: --fov = abc") in ours.
std::string conversion_message(const CLI::App& app, const std::string& what) {
    const std::string prefix = "Could not convert: ";
    const size_t eq = what.find(" = ");
    if (what.rfind(prefix, 0) != 0 || eq == std::string::npos) {
        return what;
    }
    const std::string name = what.substr(prefix.size(), eq - prefix.size());
    const std::string value = what.substr(eq + 3);
    std::string type = "valid value";
    if (const CLI::Option* opt = app.get_option_no_throw(name)) {
        // "INT:POSITIVE": the type, then the validators' descriptions.
        const std::string full = opt->get_type_name();
        const std::string t = full.substr(0, full.find(':'));
        type = t == "INT"     ? "an integer"
               : t == "UINT"  ? "a non-negative integer"
               : t == "FLOAT" ? "a number"
                              : "a valid " + t;
    }
    return name + ": '" + value + "' is not " + type;
}

bool looks_like_option(const std::string& arg) {
    return arg.size() > 1 && arg[0] == '-' && !std::isdigit(static_cast<unsigned char>(arg[1]));
}

bool has_unknown_option(const CLI::App& app) {
    for (const std::string& arg : app.remaining()) {
        if (looks_like_option(arg)) {
            return true;
        }
    }
    return false;
}

// The message for arguments CLI11 could not place: an unknown option (with the closest real
// one), or a stray positional argument.
std::string extras_message(const CLI::App& app) {
    for (const std::string& arg : app.remaining()) {
        if (looks_like_option(arg)) {
            const std::string word = arg.substr(0, arg.find('='));
            std::optional<std::string> near = closest_option(app, arg);
            return "unknown option " + word +
                   (near ? "; did you mean " + *near + "?" : " (see --help)");
        }
    }
    std::string list;
    for (const std::string& arg : app.remaining()) {
        list += (list.empty() ? "'" : ", '") + arg + "'";
    }
    return "unexpected argument" + std::string(app.remaining().size() > 1 ? "s " : " ") + list +
           " (see --help)";
}

}  // namespace

bool parse(CLI::App& app, int argc, char** argv, int* exit_code) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        *exit_code = app.exit(e) == 0 ? kExitOk : kExitUsage;
        return false;
    } catch (const CLI::CallForAllHelp& e) {
        *exit_code = app.exit(e) == 0 ? kExitOk : kExitUsage;
        return false;
    } catch (const CLI::CallForVersion& e) {
        *exit_code = app.exit(e) == 0 ? kExitOk : kExitUsage;
        return false;
    } catch (const CLI::ExtrasError&) {
        std::cerr << app.get_name() << ": error: " << extras_message(app) << "\n";
        *exit_code = kExitUsage;
        return false;
    } catch (const CLI::RequiredError& e) {
        // CLI11 checks requirements before extras: with "--ouptut x" the missing --output is a
        // consequence of the typo, which is the thing to name.
        std::cerr << app.get_name() << ": error: "
                  << (has_unknown_option(app) ? extras_message(app)
                                              : std::string(e.what()) + " (see --help)")
                  << "\n";
        *exit_code = kExitUsage;
        return false;
    } catch (const CLI::ConversionError& e) {
        std::cerr << app.get_name() << ": error: " << conversion_message(app, e.what()) << "\n";
        *exit_code = kExitUsage;
        return false;
    } catch (const CLI::ParseError& e) {
        std::cerr << app.get_name() << ": error: " << e.what() << " (see --help)\n";
        *exit_code = kExitUsage;
        return false;
    }
    return true;
}

Result<void> check_not_input(const std::string& output, const std::vector<std::string>& inputs) {
    std::error_code ec;
    for (const std::string& in : inputs) {
        if (std::filesystem::exists(output, ec) && std::filesystem::equivalent(output, in, ec)) {
            return make_error(
                ErrorCode::kInvalidArgument, output, "output would overwrite an input file");
        }
    }
    return {};
}

std::string format_duration(double seconds) {
    const long s = seconds > 0 ? std::lround(seconds) : 0;
    char buf[32];
    if (s < 60) {
        std::snprintf(buf, sizeof buf, "%lds", s);
    } else if (s < 3600) {
        std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
    } else {
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
    }
    return buf;
}

std::string progress_text(const std::string& label, double fraction, double elapsed_seconds) {
    const double f = std::clamp(fraction, 0.0, 1.0);
    std::string text = label + " " + std::to_string(static_cast<int>(f * 100.0)) + "%";
    if (f > 0.0 && f < 1.0 && elapsed_seconds >= 1.0) {
        text += " (ETA " + format_duration(elapsed_seconds * (1.0 - f) / f) + ")";
    }
    return text;
}

ProgressPrinter::ProgressPrinter(std::string label, bool quiet)
    : ProgressPrinter(
          std::move(label), quiet, ProgressSink{stderr, ::isatty(STDERR_FILENO) != 0, {}}) {}

ProgressPrinter::ProgressPrinter(std::string label, bool quiet, ProgressSink sink)
    : label_(std::move(label)), quiet_(quiet), sink_(std::move(sink)) {
    start_ = now();
}

ProgressPrinter::~ProgressPrinter() {
    finish();
}

double ProgressPrinter::now() const {
    if (sink_.seconds) {
        return sink_.seconds();
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

ProgressFn ProgressPrinter::callback() {
    return [this](double f) { update(f); };
}

void ProgressPrinter::update(double fraction) {
    if (quiet_) {
        return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) {
        return;
    }
    const double f = std::clamp(fraction, 0.0, 1.0);
    const int pct = static_cast<int>(f * 100.0);
    const double t = now();
    if (sink_.tty) {
        // A new percentage at most 10 times a second; the same one again after a second, so
        // that a slow job's ETA keeps moving.
        const double since = t - last_print_;
        if (last_print_ >= 0 && (since < 0.1 || (pct == last_percent_ && since < 1.0))) {
            return;
        }
        const std::string text = progress_text(label_, f, t - start_);
        const size_t pad = last_length_ > text.size() ? last_length_ - text.size() : 0;
        std::fprintf(sink_.stream, "\r%s%*s", text.c_str(), static_cast<int>(pad), "");
        std::fflush(sink_.stream);
        last_length_ = text.size();
    } else {
        // Not a terminal (a log file, CI): a line at each quarter, no carriage returns.
        if (last_percent_ >= 0 && pct / 25 == last_percent_ / 25) {
            return;
        }
        const double quarter = (pct / 25) * 0.25;
        std::fprintf(sink_.stream, "%s\n", progress_text(label_, quarter, t - start_).c_str());
        std::fflush(sink_.stream);
    }
    last_percent_ = pct;
    last_print_ = t;
}

void ProgressPrinter::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (quiet_ || finished_) {
        return;
    }
    finished_ = true;
    if (sink_.tty && last_percent_ >= 0) {
        const double took = now() - start_;
        std::string text = label_ + " 100%";
        if (took >= 1.0) {
            text += " (" + format_duration(took) + ")";
        }
        const size_t pad = last_length_ > text.size() ? last_length_ - text.size() : 0;
        std::fprintf(sink_.stream, "\r%s%*s\n", text.c_str(), static_cast<int>(pad), "");
        std::fflush(sink_.stream);
    }
}

std::function<void(std::string_view, double)> StageProgress::callback() {
    return [this](std::string_view stage, double fraction) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!printer_ || stage != stage_) {
            if (printer_) {
                printer_->finish();
            }
            stage_ = std::string(stage);
            printer_ = std::make_unique<ProgressPrinter>(tool_ + ": " + stage_, quiet_);
        }
        printer_->update(fraction);
    };
}

void StageProgress::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (printer_) {
        printer_->finish();
    }
}

int run_manifest(const std::string& tool,
                 const std::string& manifest,
                 const std::string& shard_text,
                 bool quiet,
                 const std::function<Outcome(const io::ManifestEntry&)>& job) {
    Result<std::vector<io::ManifestEntry>> all = io::read_manifest(manifest);
    if (!all.ok()) {
        return report_error(tool, all.error());
    }
    Result<io::Shard> shard = io::parse_shard(shard_text.empty() ? "0/1" : shard_text);
    if (!shard.ok()) {
        return report_error(tool, shard.error().with_context("--shard"));
    }
    auto note = [&](const std::string& msg) {
        if (!quiet) {
            std::fprintf(stderr, "%s: %s\n", tool.c_str(), msg.c_str());
        }
    };
    const std::vector<io::ManifestEntry> mine = io::shard(*all, shard->index, shard->count);
    // Before any stack: every output's directory (common/outputs.h).
    if (Result<void> dirs = create_output_directories(manifest, mine); !dirs.ok()) {
        return report_error(tool, dirs.error());
    }
    int rc = kExitOk;
    int done = 0, skipped = 0, failed = 0;
    for (const io::ManifestEntry& e : mine) {
        std::error_code ec;
        if (std::filesystem::exists(e.output, ec)) {
            ++skipped;
            continue;
        }
        const std::string where = manifest + ":" + std::to_string(e.line);
        note(where + ": " + e.output);
        if (Outcome f = job(e)) {
            ++failed;
            report_error(tool, f->error.with_context(where));
            rc = rc == kExitOk ? f->exit_code : rc;
        } else {
            ++done;
        }
    }
    note("batch: " + std::to_string(done) + " done, " + std::to_string(skipped) +
         " skipped (output exists), " + std::to_string(failed) + " failed");
    return rc;
}

}  // namespace hdr::cli
