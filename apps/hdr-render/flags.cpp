// SPDX-License-Identifier: MIT
#include "flags.h"

#include <cctype>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "common/options.h"

namespace hdr_render {
namespace {

using Names = std::vector<std::string_view>;

// The flags of an image render's scene (medium, probe, camera, estimator); none acts in the
// slab mode or on --combine.
const Names kSceneFlags = {"--medium",
                           "--fat",
                           "--protein",
                           "--homogenization-mpa",
                           "--phase",
                           "--sigma-s",
                           "--sigma-a",
                           "--ior",
                           "--probe",
                           "--probe-scale",
                           "--first-sample",
                           "--size",
                           "--no-refractive-nee",
                           "--single-wavelength",
                           "--hero-after",
                           "--depth-window",
                           "--noise-target",
                           "--variance-output",
                           "--delta-m",
                           "--delta-m-fraction",
                           "--bssrdf",
                           "--bssrdf-paths",
                           "--bssrdf-table",
                           "--glass-wall",
                           "--glass-base",
                           "--glass-ior"};
// The slab's own flags (--scene slab --json).
const Names kSlabFlags = {"--albedo", "--tau", "--n-rel", "--view-deg"};

hdr::Result<void> refuse(const CLI::App& app, const Names& names, const std::string& context) {
    return hdr::cli::refuse_given(app, names, context);
}

}  // namespace

hdr::Result<void> check_flags(const CLI::App& app, Mode mode, const std::string& medium) {
    switch (mode) {
        case Mode::kCombine: {
            const std::string why = "to --combine (the parts carry their own settings)";
            HDR_RETURN_IF_ERROR(refuse(app, kSceneFlags, why));
            HDR_RETURN_IF_ERROR(refuse(app, kSlabFlags, why));
            return refuse(app,
                          {"--scene",
                           "--spp",
                           "--seed",
                           "--g",
                           "--similarity",
                           "--zoned-similarity",
                           "--zoned-depth",
                           "--json"},
                          why);
        }
        case Mode::kSlab: {
            const std::string why =
                "to the slab mode (--json prints R and T; it renders no image and writes no file)";
            HDR_RETURN_IF_ERROR(refuse(app, {"-o"}, why));
            if (app.count("--zoned-similarity") == 0) {
                HDR_RETURN_IF_ERROR(refuse(app, {"--zoned-depth"}, "without --zoned-similarity"));
            }
            return refuse(app, kSceneFlags, why);
        }
        case Mode::kImage:
            break;
    }
    HDR_RETURN_IF_ERROR(
        refuse(app, kSlabFlags, "to image renders (they set the slab of --scene slab --json)"));
    if (app.count("--zoned-similarity") == 0) {
        HDR_RETURN_IF_ERROR(refuse(app, {"--zoned-depth"}, "without --zoned-similarity"));
    } else {
        HDR_RETURN_IF_ERROR(refuse(app,
                                   {"--similarity", "--delta-m", "--bssrdf"},
                                   "with --zoned-similarity (it is a model of the interior "
                                   "of its own)"));
    }
    if (app.count("--delta-m") == 0) {
        HDR_RETURN_IF_ERROR(refuse(app, {"--delta-m-fraction"}, "without --delta-m"));
    }
    if (app.count("--glass-wall") == 0) {
        HDR_RETURN_IF_ERROR(refuse(app, {"--glass-base", "--glass-ior"}, "without --glass-wall"));
    } else {
        HDR_RETURN_IF_ERROR(
            refuse(app,
                   {"--bssrdf", "--bssrdf-paths", "--bssrdf-table"},
                   "with --glass-wall (the BSSRDF profile is of a medium/air boundary, not of "
                   "a medium behind glass; the exact estimator renders the glass)"));
    }
    if (app.count("--bssrdf") == 0) {
        HDR_RETURN_IF_ERROR(refuse(app, {"--bssrdf-paths", "--bssrdf-table"}, "without --bssrdf"));
    } else {
        // The profile is of the exact medium, and no path goes inside: the interior's
        // approximations and estimator options do not act.
        HDR_RETURN_IF_ERROR(refuse(app,
                                   {"--similarity",
                                    "--delta-m",
                                    "--delta-m-fraction",
                                    "--no-refractive-nee",
                                    "--hero-after",
                                    "--depth-window"},
                                   "with --bssrdf (no path enters the medium)"));
    }
    if (app.count("--single-wavelength") != 0) {
        HDR_RETURN_IF_ERROR(refuse(app,
                                   {"--hero-after"},
                                   "with --single-wavelength (every path carries its hero "
                                   "wavelength alone from the start)"));
    }
    const std::string why = "to --medium " + medium;
    if (medium == "hg") {
        HDR_RETURN_IF_ERROR(refuse(app,
                                   {"--fat", "--protein", "--homogenization-mpa", "--phase"},
                                   why + " (--sigma-s, --sigma-a and --g set it)"));
        return refuse(app,
                      {"--delta-m", "--delta-m-fraction"},
                      why + " (Henyey-Greenstein has no peak to truncate)");
    }
    if (medium == "milk") {
        return refuse(app, {"--sigma-s", "--sigma-a", "--g"}, why + " (those set --medium hg)");
    }
    if (medium == "water" || medium == "ice") {
        return refuse(
            app,
            {"--fat", "--protein", "--homogenization-mpa", "--sigma-s", "--sigma-a", "--g"},
            why);
    }
    return {};
}

hdr::Result<std::pair<int, int>> parse_size(const std::string& text) {
    auto bad = [&] {
        return hdr::make_error(
            hdr::ErrorCode::kInvalidArgument,
            "--size",
            "must be WxH with two positive integers, e.g. 512x512, got '" + text + "'");
    };
    const size_t x = text.find('x');
    if (x == std::string::npos) {
        return bad();
    }
    int wh[2] = {0, 0};
    const std::string parts[2] = {text.substr(0, x), text.substr(x + 1)};
    for (int i = 0; i < 2; ++i) {
        const std::string& p = parts[i];
        if (p.empty() || p.size() > 9) {
            return bad();
        }
        for (char c : p) {
            if (!std::isdigit(static_cast<unsigned char>(c))) {
                return bad();
            }
        }
        wh[i] = std::atoi(p.c_str());
    }
    return std::pair<int, int>{wh[0], wh[1]};
}

}  // namespace hdr_render
