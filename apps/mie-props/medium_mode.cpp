// SPDX-License-Identifier: MIT
// The --medium form of mie-props: optical properties of milk, natural water or ice from
// their composition (hdr::media).
//
//   mie-props --medium milk --fat 3.5 --protein 3.0 [--homogenization-mpa 20] [--json]
//   mie-props --medium water --salinity 35 --minerals VF --algae VF [--json]
//   mie-props --medium ice --temperature -5 --salinity 4 --density 0.9 [--json]
//   mie-props --medium milk --export pbrt-v4|mitsuba3 FILE [--tabphase-size N] [--export-name S]

#include <algorithm>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hdr/io/atomic_file.h"
#include "hdr/media/export.h"
#include "hdr/media/ice.h"
#include "hdr/media/medium_kind.h"
#include "hdr/media/milk.h"
#include "hdr/media/natural_water.h"

#include "common/cli.h"
#include "common/outputs.h"
#include "modes.h"

namespace mie_props {
namespace {

constexpr const char* kTool = "mie-props";

using hdr::media::MediumKind;

class MediumMode : public Mode {
public:
    std::string usage() const override {
        return "--medium milk|water|ice [--fat W --protein W --homogenization-mpa P] "
               "[--salinity S --temperature T --minerals VF --algae VF --density RHO] "
               "[--first-nm L --last-nm L --step-nm D] [--json] "
               "[--export pbrt-v4|mitsuba3 FILE [--tabphase-size N] [--export-name S]]";
    }

    void add_options(CLI::App& app) override {
        medium_opt_ = app.add_option(
            "--medium", medium_, "medium from composition: " + hdr::media::medium_kind_names());
        add(app, "--fat", fat_, "milk: fat, weight-% (default 3.5)");
        add(app, "--protein", protein_, "milk: protein, weight-% (default 3.4)");
        add(app,
            "--homogenization-mpa",
            mpa_,
            "milk: homogenisation pressure, MPa in [0, 50], 0 = none (default: Frisvad's "
            "fixed fat sizes)");
        add(app, "--salinity", salinity_, "water/ice: salinity, ppt (default 35 / 4)");
        add(app,
            "--temperature",
            temperature_,
            "water/ice: temperature, C (default 20 / -5; ice: [-30, -0.5])");
        add(app, "--minerals", minerals_, "water: mineral volume fraction (default 0)");
        add(app, "--algae", algae_, "water: algae volume fraction (default 0)");
        add(app, "--density", density_, "ice: bulk density, g/cm^3 (default 0.9)");
        add(app, "--first-nm", first_nm_, "first wavelength, nm (default 375)");
        add(app, "--last-nm", last_nm_, "last wavelength, nm (default 775)");
        add(app, "--step-nm", step_nm_, "wavelength step, nm (default 25)");
        export_opt_ = app.add_option("--export",
                                     export_,
                                     "write the medium for another renderer: FORMAT FILE, FORMAT "
                                     "one of " +
                                         hdr::media::export_format_names() +
                                         " (delta-M-consistent values; see hdr/media/export.h)")
                          ->expected(2);
        tabphase_opt_ = app.add_option(
            "--tabphase-size", tabphase_size_, "--export mitsuba3: tabphase nodes (default 1024)");
        name_opt_ = app.add_option("--export-name",
                                   export_name_,
                                   "--export: the medium's name in the file (default: "
                                   "the medium)");
    }

    bool selected() const override {
        if (medium_opt_->count() > 0 || export_opt_->count() > 0 || tabphase_opt_->count() > 0 ||
            name_opt_->count() > 0) {
            return true;
        }
        for (const auto& [name, opt] : opts_) {
            if (opt->count() > 0) {
                return true;
            }
        }
        return false;
    }

    int run(const CommonArgs& common) override {
        if (medium_opt_->count() == 0) {
            std::cerr << kTool << ": error: composition flags need --medium ("
                      << hdr::media::medium_kind_names() << ")\n";
            return hdr::cli::kExitUsage;
        }
        auto kind = hdr::media::parse_medium_kind(medium_);
        if (!kind.ok()) {
            return hdr::cli::report_error(kTool, kind.error());
        }
        if (!common.angles_deg.empty()) {
            std::cerr << kTool << ": error: --angles applies to the single-sphere forms only\n";
            return hdr::cli::kExitUsage;
        }
        if (int rc = check_applicable(*kind); rc != hdr::cli::kExitOk) {
            return rc;
        }
        std::optional<hdr::media::ExportFormat> format;
        if (int rc = check_export(&format); rc != hdr::cli::kExitOk) {
            return rc;
        }
        hdr::media::MediumOptions options;
        options.phase_tables = format.has_value();  // the phase function the target can hold
        options.first_nm = first_nm_.value_or(options.first_nm);
        options.last_nm = last_nm_.value_or(options.last_nm);
        options.step_nm = step_nm_.value_or(options.step_nm);
        options.threads = common.threads;

        hdr::cli::ProgressPrinter progress(std::string(kTool) + ": " + medium_, common.quiet);
        hdr::Result<hdr::media::OpticalProperties> result = hdr::Error{};
        switch (*kind) {
            case MediumKind::kMilk: {
                hdr::media::MilkParams p;
                p.fat_weight_percent = fat_.value_or(p.fat_weight_percent);
                p.protein_weight_percent = protein_.value_or(p.protein_weight_percent);
                p.homogenization_mpa = mpa_;
                result = hdr::media::compute_milk(p, options, progress.callback());
                break;
            }
            case MediumKind::kWater: {
                hdr::media::WaterParams p;
                p.salinity_ppt = salinity_.value_or(p.salinity_ppt);
                p.temperature_c = temperature_.value_or(p.temperature_c);
                p.mineral_volume_fraction = minerals_.value_or(0.0);
                p.algae_volume_fraction = algae_.value_or(0.0);
                result = hdr::media::compute_water(p, options, progress.callback());
                break;
            }
            case MediumKind::kIce: {
                hdr::media::IceParams p;
                p.salinity_ppt = salinity_.value_or(p.salinity_ppt);
                p.temperature_c = temperature_.value_or(p.temperature_c);
                p.density_g_cm3 = density_.value_or(p.density_g_cm3);
                result = hdr::media::compute_ice(p, options, progress.callback());
                break;
            }
        }
        progress.finish();
        if (!result.ok()) {
            return hdr::cli::report_error(kTool, result.error());
        }
        if (format) {
            hdr::media::ExportOptions eo;
            eo.name = export_name_;
            eo.tabphase_size = tabphase_size_;
            auto text = hdr::media::export_medium(*result, *format, eo);
            if (!text.ok()) {
                return hdr::cli::report_error(kTool, text.error());
            }
            if (auto w = hdr::io::write_file_atomically(export_[1], *text); !w.ok()) {
                return hdr::cli::report_error(kTool, w.error());
            }
        }
        std::cout << (common.json ? hdr::media::to_json(*result) : result->to_string());
        return hdr::cli::kExitOk;
    }

private:
    void add(CLI::App& app,
             const std::string& name,
             std::optional<double>& v,
             const std::string& help) {
        opts_.emplace_back(name, app.add_option(name, v, help));
    }

    // A flag of another medium is a usage error, not silently ignored.
    int check_applicable(MediumKind kind) const {
        const std::vector<std::pair<std::string, std::vector<MediumKind>>> scope = {
            {"--fat", {MediumKind::kMilk}},
            {"--protein", {MediumKind::kMilk}},
            {"--homogenization-mpa", {MediumKind::kMilk}},
            {"--salinity", {MediumKind::kWater, MediumKind::kIce}},
            {"--temperature", {MediumKind::kWater, MediumKind::kIce}},
            {"--minerals", {MediumKind::kWater}},
            {"--algae", {MediumKind::kWater}},
            {"--density", {MediumKind::kIce}},
        };
        for (const auto& [name, opt] : opts_) {
            if (opt->count() == 0) {
                continue;
            }
            for (const auto& [flag, kinds] : scope) {
                if (flag == name && std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
                    std::cerr << kTool << ": error: " << flag << " does not apply to --medium "
                              << medium_ << "\n  mie-props " << usage() << "\n";
                    return hdr::cli::kExitUsage;
                }
            }
        }
        return hdr::cli::kExitOk;
    }

    // --export FORMAT FILE (and its options), checked before any work: the format, the name,
    // a writable file; --tabphase-size only for mitsuba3, the options only with --export.
    int check_export(std::optional<hdr::media::ExportFormat>* format) const {
        auto usage_error = [&](const std::string& msg) {
            std::cerr << kTool << ": error: " << msg << "\n";
            return hdr::cli::kExitUsage;
        };
        if (export_opt_->count() == 0) {
            if (tabphase_opt_->count() > 0 || name_opt_->count() > 0) {
                return usage_error(
                    std::string(tabphase_opt_->count() ? "--tabphase-size" : "--export-name") +
                    " applies to --export only");
            }
            return hdr::cli::kExitOk;
        }
        auto f = hdr::media::parse_export_format(export_[0]);
        if (!f.ok()) {
            return hdr::cli::report_error(kTool, f.error().with_context("--export"));
        }
        if (tabphase_opt_->count() > 0 && *f != hdr::media::ExportFormat::kMitsuba3) {
            return usage_error(
                "--tabphase-size applies to --export mitsuba3 only (pbrt-v4 "
                "holds one Henyey-Greenstein g)");
        }
        hdr::media::ExportOptions eo;
        eo.name = export_name_;
        eo.tabphase_size = tabphase_size_;
        if (auto v = eo.validate(); !v.ok()) {
            return hdr::cli::report_error(kTool, v.error());
        }
        if (auto r = hdr::cli::check_outputs({{"--export", export_[1]}}, {}); !r.ok()) {
            return hdr::cli::report_error(kTool, r.error());
        }
        *format = *f;
        return hdr::cli::kExitOk;
    }

    std::string medium_;
    CLI::Option* medium_opt_ = nullptr;
    std::vector<std::string> export_;
    int tabphase_size_ = 1024;
    std::string export_name_;
    CLI::Option* export_opt_ = nullptr;
    CLI::Option* tabphase_opt_ = nullptr;
    CLI::Option* name_opt_ = nullptr;
    std::optional<double> fat_, protein_, mpa_, salinity_, temperature_, minerals_, algae_,
        density_, first_nm_, last_nm_, step_nm_;
    std::vector<std::pair<std::string, CLI::Option*>> opts_;
};

}  // namespace

std::unique_ptr<Mode> make_medium_mode() {
    return std::make_unique<MediumMode>();
}

}  // namespace mie_props
