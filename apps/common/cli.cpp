// SPDX-License-Identifier: MIT
#include "common/cli.h"

#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "hdr/core/version.h"
#include "hdr/io/stack_file.h"

#include "common/interrupt.h"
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

bool parse(CLI::App& app, int argc, char** argv, int* exit_code) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int rc = app.exit(e);
        *exit_code = rc == 0 ? kExitOk : kExitUsage;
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

ProgressPrinter::ProgressPrinter(std::string label, bool quiet)
    : label_(std::move(label)), quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}

ProgressPrinter::~ProgressPrinter() {
    finish();
}

ProgressFn ProgressPrinter::callback() {
    return [this](double f) { update(f); };
}

void ProgressPrinter::update(double fraction) {
    if (quiet_) {
        return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    int pct = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
    auto now = std::chrono::steady_clock::now();
    if (tty_) {
        if (pct == last_percent_ || now - last_print_ < std::chrono::milliseconds(100)) {
            return;
        }
        std::fprintf(stderr, "\r%s %3d%%", label_.c_str(), pct);
        std::fflush(stderr);
    } else {
        // Not a terminal (a log file, CI): a line at each quarter, no carriage returns.
        if (pct / 25 == last_percent_ / 25 && last_percent_ >= 0) {
            return;
        }
        std::fprintf(stderr, "%s %d%%\n", label_.c_str(), pct / 25 * 25);
    }
    last_percent_ = pct;
    last_print_ = now;
}

void ProgressPrinter::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (quiet_ || finished_) {
        return;
    }
    finished_ = true;
    if (tty_ && last_percent_ >= 0) {
        std::fprintf(stderr, "\r%s 100%%\n", label_.c_str());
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
            printer_ = std::make_unique<ProgressPrinter>(stage_, quiet_);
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
