// SPDX-License-Identifier: MIT
#include "profile_cache.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>

#include "common/cli.h"

namespace hdr_render {
namespace {

constexpr const char* kTool = "hdr-render";

hdr::Result<void> write_table(const std::string& path, const std::string& text) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path dir = fs::path(path).parent_path();
    if (!dir.empty()) {
        fs::create_directories(dir, ec);
    }
    const std::string tmp = path + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << text;
        out.close();
        if (!out) {
            fs::remove(tmp, ec);
            return hdr::make_error(
                hdr::ErrorCode::kIoError, path, "cannot write the profile table");
        }
    }
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        return hdr::make_error(hdr::ErrorCode::kIoError, path, "cannot write the profile table");
    }
    return {};
}

}  // namespace

std::string default_profile_path(uint64_t key) {
    std::string base;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0') {
        base = x;
    } else if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') {
        base = std::string(h) + "/.cache";
    } else {
        return "";
    }
    char name[64];
    std::snprintf(name, sizeof name, "diffuse-profile-%016" PRIx64 ".txt", key);
    return base + "/libhdr/" + name;
}

hdr::Result<std::shared_ptr<const hdr::render::DiffuseProfile>> load_or_compute_profile(
    const hdr::render::Medium& medium,
    float ior,
    const hdr::render::ProfileParams& params,
    const std::string& table,
    bool explicit_table,
    bool quiet) {
    using hdr::render::DiffuseProfile;
    const uint64_t key = DiffuseProfile::fingerprint(medium, ior, params);
    if (!table.empty()) {
        std::ifstream in(table, std::ios::binary);
        if (in) {
            std::ostringstream text;
            text << in.rdbuf();
            auto p = DiffuseProfile::from_text(text.str(), table, key);
            if (p.ok()) {
                if (!quiet) {
                    std::cerr << kTool << ": diffuse profile read from " << table << "\n";
                }
                return std::make_shared<const DiffuseProfile>(std::move(*p));
            }
            if (explicit_table) {
                return p.error();  // another medium's table: not overwritten
            }
        }
    }
    hdr::cli::ProgressPrinter progress(std::string(kTool) + ": diffuse profile", quiet);
    hdr::render::ProfileReport report;
    auto p = DiffuseProfile::compute(medium, ior, params, &report, progress.callback());
    progress.finish();
    if (!p.ok()) {
        return p.error();
    }
    if (!quiet) {
        std::cerr << kTool << ": diffuse profile: " << params.paths << " walks x "
                  << p->lambda_nm().size() << " wavelengths, " << report.events << " events, "
                  << report.seconds << " s\n";
    }
    if (!table.empty()) {
        if (auto w = write_table(table, p->to_text()); !w.ok()) {
            if (explicit_table) {
                return w.error();
            }
            if (!quiet) {
                std::cerr << kTool << ": note: " << w.error().message << "; not cached\n";
            }
        }
    }
    return std::make_shared<const DiffuseProfile>(std::move(*p));
}

}  // namespace hdr_render
