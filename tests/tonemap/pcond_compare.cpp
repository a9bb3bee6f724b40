// SPDX-License-Identifier: MIT
// Side-by-side check of tonemap_ward against Radiance's pcond (issue #19): for each image and
// each part of the human model, run pcond (the authors' implementation) on the same .hdr file,
// run our operator in process on the same pixels with pcond's settings, encode both the same
// way (per-channel clip to [0, 1], sRGB, 8 bits) and compare; also compare our mapping curve
// with the one pcond writes with -x. Exits 0 when every case is within its bound, 1 when one
// is not, 2 on an I/O failure, and 77 (CTest SKIP_RETURN_CODE) when pcond is not installed.
//
// Usage: pcond_compare --bin DIR --work DIR [--plain-bound B] [--human-bound B]
//                      [--map-bound E] [--parts] [--dim F] [--pcond-compat] [--primaries]
//                      [--seed N] image...
//   Bounds: mean |difference| of the 8-bit codes (default 3 plain, 4 with a human part), and
//   the largest |ln Ld_ours - ln Ld_pcond| / ln(Ld_max / Ld_min) over pcond's -x points
//   (default 0.04).
//   image: .hdr, .exr or .pfm; it is written as .hdr (as hdr-convert does: no PRIMARIES line
//   unless the image has primaries; --primaries adds Rec.709/D65) so that pcond and we read the
//   same quantised pixels.
//   --parts: also run -v, -s, -c and -a alone (reported, bounded by the human bound).
//   --dim F: multiply the pixels by F first (a night version of a day scene, so that colour
//   loss and acuity loss have something to do).
//   --pcond-compat: our side with WardCompat::pcond().

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "hdr/core/metadata.h"
#include "hdr/io/image_io.h"
#include "hdr/tonemap/display.h"
#include "hdr/tonemap/ward_histogram.h"

namespace fs = std::filesystem;
using namespace hdr;

namespace {

constexpr int kSkip = 77;

struct Mode {
    std::string name;   // "plain", "v", "s", "c", "a", "h"
    std::string flags;  // pcond flags
    tonemap::HumanVisibility human;
};

std::vector<Mode> modes(bool parts) {
    std::vector<Mode> m{{"plain", "", {}}};
    if (parts) {
        m.push_back({"v", "-v", {false, true, false, false}});
        m.push_back({"s", "-s", {true, false, false, false}});
        m.push_back({"c", "-c", {false, false, true, false}});
        m.push_back({"a", "-a", {false, false, false, true}});
    }
    m.push_back({"h", "-h", tonemap::HumanVisibility::all()});
    return m;
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

// 8-bit sRGB code of a linear display value clipped to [0, 1] (what ra_tiff / ra_ppm do with
// pcond's output, with sRGB in place of their pure gamma; the same for both sides).
int code(float v) {
    tonemap::DisplayParams d;
    return static_cast<int>(std::lround(255.0 * tonemap::encode_display(v, d)));
}

// pcond -x: "world_luminance display_luminance" per histogram bin centre (cd/m²).
std::vector<std::pair<double, double>> read_map(const std::string& path) {
    std::vector<std::pair<double, double>> m;
    std::ifstream in(path);
    double a = 0;
    double b = 0;
    while (in >> a >> b) {
        m.emplace_back(a, b);
    }
    return m;
}

struct Outcome {
    double mean_abs = 0.0;     // of 8-bit codes, all channels
    double mean_signed = 0.0;  // ours - pcond
    double map_err = 0.0;      // max |ln Ld_ours - ln Ld_pcond| / ln(Ld_max / Ld_min)
    double pcond_s = 0.0;      // pcond wall time
    std::string notes;
};

bool run_case(const std::string& bin,
              const std::string& hdr_path,
              const Image& input,
              const Mode& mode,
              const std::string& stem,
              bool compat,
              uint64_t seed,
              Outcome* out) {
    const std::string result = stem + "." + mode.name + ".pcond.hdr";
    const std::string map = stem + "." + mode.name + ".map";
    const std::string err = stem + "." + mode.name + ".err";
    const std::string cmd = "PATH=" + shell_quote(bin) + ":\"$PATH\" pcond " + mode.flags + " -x " +
                            shell_quote(map) + " " + shell_quote(hdr_path) + " " +
                            shell_quote(result) + " 2>" + shell_quote(err);
    if (std::system(cmd.c_str()) != 0) {
        std::cerr << "pcond failed: " << cmd << " (see " << err << ")\n";
        return false;
    }
    auto theirs = io::read_image(result);
    if (!theirs.ok()) {
        std::cerr << theirs.error() << "\n";
        return false;
    }
    // pcond's linear mode records its scale as EXPOSURE (which the reader divided out): the
    // display values are the file's pixel values, so multiply it back in.
    const double ex = theirs->metadata().get_double(kMetaExposure).value_or(1.0);
    tonemap::WardParams p;
    p.human = mode.human;
    p.display.transfer = tonemap::TransferFunction::kLinear;
    p.seed = seed;
    if (compat) {
        p.compat = tonemap::WardCompat::pcond();
    }
    if (const char* only = std::getenv("PCOND_COMPARE_COMPAT")) {
        // Exploration: a comma-separated subset of ceiling,cdf,veil,acuity,luminance.
        const std::string l = only;
        p.compat.ceiling_current_total = l.find("ceiling") != std::string::npos;
        p.compat.cdf_before_last_trim = l.find("cdf") != std::string::npos;
        p.compat.veil_small_angle = l.find("veil") != std::string::npos;
        p.compat.acuity_half_solid_angle = l.find("acuity") != std::string::npos;
        p.compat.radiance_luminance = l.find("luminance") != std::string::npos;
    }
    auto ours = tonemap::tonemap_ward(input, p);
    if (!ours.ok()) {
        std::cerr << ours.error() << "\n";
        return false;
    }
    const Image& a = ours->image;
    const Image& b = *theirs;
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != 3) {
        std::cerr << "size mismatch\n";
        return false;
    }
    double sum = 0.0;
    double signed_sum = 0.0;
    const auto da = a.data();
    const auto db = b.data();
    Image diff(a.width(), a.height(), 3);
    for (size_t i = 0; i < da.size(); ++i) {
        const int d = code(da[i]) - code(static_cast<float>(db[i] * ex));
        sum += std::abs(d);
        signed_sum += d;
        diff.data()[i] = 0.5f + static_cast<float>(d) / 32.0f;  // grey 0.5 = equal
    }
    if (std::getenv("PCOND_COMPARE_DIFF") != nullptr) {
        (void)io::write_image(stem + "." + mode.name + ".diff.png", diff);
        (void)io::write_image(stem + "." + mode.name + ".ours.hdr", a);
    }
    out->mean_abs = sum / static_cast<double>(da.size());
    out->mean_signed = signed_sum / static_cast<double>(da.size());
    const auto m = read_map(map);
    const tonemap::WardCurve& c = ours->report.curve;
    const double range = std::log(c.ld_max / c.ld_min);
    out->map_err = 0.0;
    for (auto [lw, ld] : m) {
        if (c.linear) {
            // pcond3.c putmapping writes scalef · Lw in linear mode, and scalef still holds
            // mapimage's factor WHTEFFICACY / Ld_max (display values, not cd/m²): undo it, and
            // skip the points it clamped at the wrong place.
            if (!(ld > c.ld_min && ld < c.ld_max)) {
                continue;
            }
            ld *= c.ld_max / 179.0;
        }
        const double mine = c.display_luminance(lw);
        if (std::getenv("PCOND_COMPARE_VERBOSE") != nullptr) {
            std::cout << "  map " << mode.name << " Lw " << lw << " pcond " << ld << " ours "
                      << mine << "\n";
        }
        out->map_err = std::max(out->map_err, std::abs(std::log(mine / ld)) / range);
    }
    for (const std::string& n : ours->report.notes) {
        out->notes += n + "; ";
    }
    if (ours->report.linear_fallback) {
        out->notes += "linear: " + ours->report.fallback_reason + "; ";
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    std::string bin;
    std::string work;
    double plain_bound = 3.0;
    double human_bound = 4.0;
    double map_bound = 0.04;
    bool parts = false;
    bool compat = false;
    bool primaries = false;
    double dim = 1.0;
    uint64_t seed = 1;
    std::vector<std::string> images;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
        if (a == "--bin") {
            bin = next();
        } else if (a == "--work") {
            work = next();
        } else if (a == "--plain-bound") {
            plain_bound = std::atof(next().c_str());
        } else if (a == "--human-bound") {
            human_bound = std::atof(next().c_str());
        } else if (a == "--map-bound") {
            map_bound = std::atof(next().c_str());
        } else if (a == "--parts") {
            parts = true;
        } else if (a == "--pcond-compat") {
            compat = true;
        } else if (a == "--dim") {
            dim = std::atof(next().c_str());
        } else if (a == "--primaries") {
            primaries = true;
        } else if (a == "--seed") {
            seed = std::strtoull(next().c_str(), nullptr, 10);
        } else {
            images.push_back(a);
        }
    }
    if (bin.empty() || work.empty() || images.empty()) {
        std::cerr << "usage: pcond_compare --bin DIR --work DIR [options] image...\n";
        return 2;
    }
    if (!fs::exists(fs::path(bin) / "pcond") || !fs::exists(fs::path(bin) / "pfilt")) {
        std::cout << "SKIPPED: Radiance's pcond and pfilt are not in " << bin
                  << " (see ../shared/tools/radiance/README); nothing compared\n";
        return kSkip;
    }
    fs::create_directories(work);
    bool all_ok = true;
    std::cout << std::fixed << std::setprecision(3);
    for (const std::string& path : images) {
        auto im = io::read_image(path);
        if (!im.ok()) {
            std::cerr << im.error() << "\n";
            return 2;
        }
        if (primaries && !im->metadata().contains(kMetaPrimaries)) {
            // Say that the pixels are Rec.709/D65. pcond then computes luminance from them,
            // but also converts its output to Radiance's standard primaries with an
            // equal-energy white (pcond.c main picks the output primaries before reading the
            // header; pcond2.c matscan), which we do not do: see README.md.
            im->metadata().set(kMetaPrimaries, "0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329");
        }
        if (dim != 1.0) {
            for (float& v : im->data()) {
                v *= static_cast<float>(dim);
            }
        }
        const std::string stem =
            (fs::path(work) / fs::path(path).stem()).string() + (dim != 1.0 ? ".dim" : "");
        const std::string hdr_path = stem + ".in.hdr";
        if (auto w = io::write_image(hdr_path, *im); !w.ok()) {
            std::cerr << w.error() << "\n";
            return 2;
        }
        // Both sides read the same RGBE pixels.
        auto same = io::read_image(hdr_path);
        if (!same.ok()) {
            std::cerr << same.error() << "\n";
            return 2;
        }
        for (const Mode& mode : modes(parts)) {
            Outcome o;
            if (!run_case(bin, hdr_path, *same, mode, stem, compat, seed, &o)) {
                return 2;
            }
            const double bound = mode.name == "plain" ? plain_bound : human_bound;
            const bool ok = o.mean_abs <= bound && o.map_err <= map_bound;
            all_ok &= ok;
            std::cout << fs::path(stem).filename().string() << " " << std::setw(5) << mode.name
                      << "  mean |diff| " << std::setw(6) << o.mean_abs << "/255 (bound " << bound
                      << ", signed " << std::setw(6) << o.mean_signed << ")  mapping max err "
                      << std::setw(6) << o.map_err << (ok ? "  ok" : "  FAIL")
                      << (o.notes.empty() ? "" : "  [" + o.notes + "]") << "\n";
        }
    }
    return all_ok ? 0 : 1;
}
