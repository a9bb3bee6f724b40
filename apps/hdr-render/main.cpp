// SPDX-License-Identifier: MIT
// hdr-render: Monte Carlo renders of media under light probes, the slab validation mode, and
// the combination of partial renders split across machines.
//
//   hdr-render --scene milk-glass|sphere|box|slab [--medium milk --fat 3.5 --protein 3.0 ...]
//              [--probe FILE] [--spp N] [--size WxH] [--seed S] [--threads N] -o OUT.{exr,hdr}
//              [--bssrdf [--bssrdf-paths N] [--bssrdf-table FILE]]
//              [--glass-wall MM [--glass-base MM] [--glass-ior N]]
//              [--hero-after K] [--depth-window]
//   hdr-render --scene slab --albedo A --tau T --g G --n-rel N [--view-deg D] --spp N --json
//   hdr-render --combine PART.exr... -o OUT.exr

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "hdr/core/format.h"
#include "hdr/io/image_io.h"
#include "hdr/media/ice.h"
#include "hdr/media/medium_kind.h"
#include "hdr/media/milk.h"
#include "hdr/media/natural_water.h"
#include "hdr/pipeline/light_probe.h"
#include "hdr/render/renderer.h"

#include "common/cli.h"
#include "common/options.h"
#include "common/outputs.h"
#include "common/resources.h"
#include "flags.h"
#include "profile_cache.h"

namespace {

constexpr const char* kTool = "hdr-render";
std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
    g_interrupted = true;
}

struct Options {
    std::string scene = "milk-glass", medium = "milk", probe, output, size = "512x512";
    std::string phase = "mie", variance_output;
    double noise_target = 0.0, delta_m_fraction = hdr::render::kDefaultDeltaMFraction;
    bool delta_m = false, bssrdf = false;
    double glass_wall = 0.0, glass_base = hdr::render::GlassWall{}.base,
           glass_ior = hdr::render::GlassWall{}.ior;
    bool zoned = false;  // --zoned-similarity, with --zoned-depth D
    double zoned_depth = hdr::render::kDefaultZonedDepth;
    int64_t bssrdf_paths = hdr::render::ProfileParams{}.paths;
    std::string bssrdf_table;
    std::vector<std::string> combine;
    double fat = 3.5, protein = 3.4, homogenization = -1.0;
    double sigma_s = 1.0, sigma_a = 0.01, g = 0.8, ior = 0.0, probe_scale = 1.0;
    double albedo = 0.9, tau = 2.0, n_rel = 1.0, view_deg = 0.0;
    int64_t spp = 64, first_sample = 0;
    uint64_t seed = 1;
    int threads = 0;
    bool json = false, quiet = false, similarity = false, no_refractive_nee = false,
         single_wavelength = false;
    int64_t hero_after = -1;  // --hero-after K (< 0: not given)
    bool depth_window = false;
};

void print_json(const hdr::render::SlabResult& r) {
    std::printf(
        "{\"reflectance\": %.6f, \"reflectance_se\": %.6f, \"transmittance\": %.6f, "
        "\"transmittance_se\": %.6f}\n",
        r.reflectance,
        r.reflectance_se,
        r.transmittance,
        r.transmittance_se);
}

// The optical properties of a composition model of hdr::media: milk from the flags, water
// and ice with their defaults.
hdr::Result<hdr::media::OpticalProperties> compute_properties(const Options& o,
                                                              hdr::media::MediumKind kind) {
    hdr::media::MediumOptions mo;
    mo.phase_tables = o.phase == "mie";
    if (kind == hdr::media::MediumKind::kMilk) {
        hdr::media::MilkParams mp;
        mp.fat_weight_percent = o.fat;
        mp.protein_weight_percent = o.protein;
        if (o.homogenization >= 0) {
            mp.homogenization_mpa = o.homogenization;
        }
        return hdr::media::compute_milk(mp, mo);
    }
    if (kind == hdr::media::MediumKind::kWater) {
        return hdr::media::compute_water(hdr::media::WaterParams{}, mo);
    }
    return hdr::media::compute_ice(hdr::media::IceParams{}, mo);
}

// The medium and its refractive index from the flags: "hg", a Henyey-Greenstein medium from
// --sigma-s/--sigma-a/--g, or a composition model of hdr::media.
hdr::Result<std::shared_ptr<const hdr::render::Medium>> make_medium(const Options& o, float* ior) {
    const bool hg = o.medium == "hg";
    auto kind = hdr::media::parse_medium_kind(o.medium);
    if (!hg && !kind.ok()) {
        return hdr::make_error(hdr::ErrorCode::kInvalidArgument,
                               "",
                               "unknown medium '" + o.medium +
                                   "' (valid: " + hdr::media::medium_kind_names() + ", hg)");
    }
    if (o.phase != "mie" && o.phase != "hg") {
        return hdr::make_error(hdr::ErrorCode::kInvalidArgument,
                               "",
                               "unknown phase '" + o.phase + "' (valid: mie, hg)");
    }
    if (hg) {
        *ior = o.ior > 0 ? static_cast<float>(o.ior) : 1.33f;
        HDR_ASSIGN_OR_RETURN(hdr::render::Medium m,
                             hdr::render::Medium::create_hg({550.0f},
                                                            {static_cast<float>(o.sigma_s)},
                                                            {static_cast<float>(o.sigma_a)},
                                                            {static_cast<float>(o.g)}));
        return std::make_shared<const hdr::render::Medium>(std::move(m));
    }
    HDR_ASSIGN_OR_RETURN(const hdr::media::OpticalProperties props, compute_properties(o, *kind));
    *ior = o.ior > 0 ? static_cast<float>(o.ior) : static_cast<float>(props.real_index_near(550));
    HDR_ASSIGN_OR_RETURN(hdr::render::Medium m, hdr::render::Medium::from_properties(props));
    return std::make_shared<const hdr::render::Medium>(std::move(m));
}

// The light probe: --probe (never also the output), or the built-in sky.
hdr::Result<std::shared_ptr<const hdr::render::LightProbe>> make_environment(const Options& o) {
    if (o.probe.empty()) {
        return std::make_shared<const hdr::render::LightProbe>(hdr::render::builtin_sky());
    }
    HDR_RETURN_IF_ERROR(hdr::cli::check_not_input(o.output, {o.probe}));
    HDR_ASSIGN_OR_RETURN(hdr::render::LightProbe probe, hdr::pipeline::read_light_probe(o.probe));
    return std::make_shared<const hdr::render::LightProbe>(std::move(probe));
}

// The built-in scene `kind` holding the medium of the flags under the probe, framed for an
// image of aspect width/height `aspect`.
hdr::Result<hdr::render::Scene> make_scene(const Options& o,
                                           hdr::render::SceneKind kind,
                                           float aspect) {
    HDR_ASSIGN_OR_RETURN(std::shared_ptr<const hdr::render::LightProbe> env, make_environment(o));
    float ior = 1.0f;
    HDR_ASSIGN_OR_RETURN(std::shared_ptr<const hdr::render::Medium> medium, make_medium(o, &ior));
    if (o.similarity) {
        medium = std::make_shared<const hdr::render::Medium>(medium->similarity());
    }
    if (o.delta_m) {
        HDR_ASSIGN_OR_RETURN(hdr::render::Medium m, medium->delta_m(o.delta_m_fraction));
        medium = std::make_shared<const hdr::render::Medium>(std::move(m));
    }
    std::optional<hdr::render::GlassWall> wall;
    if (o.glass_wall != 0.0) {
        if (kind == hdr::render::SceneKind::kSphere) {
            return hdr::make_error(hdr::ErrorCode::kInvalidArgument,
                                   "--glass-wall",
                                   "the sphere scene has no glass (milk-glass, box and slab do)");
        }
        if (!(o.glass_wall > 0.0) || !(o.glass_base > 0.0) || !(o.glass_ior > 0.0)) {
            return hdr::make_error(hdr::ErrorCode::kInvalidArgument,
                                   "--glass-wall",
                                   "the wall, its base (--glass-base) and --glass-ior must be > 0");
        }
        wall = hdr::render::GlassWall{};
        wall->thickness = static_cast<float>(o.glass_wall);
        wall->base = static_cast<float>(o.glass_base);
        wall->ior = static_cast<float>(o.glass_ior);
    }
    hdr::render::Scene scene =
        hdr::render::make_builtin_scene(kind, medium, ior, env, aspect, wall);
    scene.environment_scale = static_cast<float>(o.probe_scale);
    return scene;
}

// What the flags render, in words: recorded with the image so that --combine refuses parts
// of different scenes. Everything that changes the expected image is in it; the estimator's
// options (--no-refractive-nee, --single-wavelength, --hero-after, --depth-window) are not, as
// every estimator is unbiased.
std::string scene_label(const Options& o) {
    auto num = [](double v) { return hdr::format_number(v); };
    std::string s = "scene=" + o.scene + " medium=" + o.medium;
    if (o.medium == "hg") {
        s += " sigma_s=" + num(o.sigma_s) + " sigma_a=" + num(o.sigma_a) + " g=" + num(o.g);
    } else {
        if (o.medium == "milk") {
            s += " fat=" + num(o.fat) + " protein=" + num(o.protein) +
                 " homogenization=" + num(o.homogenization);
        }
        s += " phase=" + o.phase;
    }
    s += " ior=" + num(o.ior) + " probe=" +
         (o.probe.empty() ? std::string("builtin-sky")
                          : std::filesystem::path(o.probe).filename().string()) +
         " probe_scale=" + num(o.probe_scale) + (o.similarity ? " similarity" : "") +
         (o.delta_m ? " delta_m=" + num(o.delta_m_fraction) : "") +
         (o.bssrdf ? " bssrdf paths=" + std::to_string(o.bssrdf_paths) : "") +
         (o.glass_wall != 0.0 ? " glass_wall=" + num(o.glass_wall) + " glass_base=" +
                                    num(o.glass_base) + " glass_ior=" + num(o.glass_ior)
                              : "") +
         (o.zoned ? " zoned_similarity=" + num(o.zoned_depth) : "");
    return s;
}

int run_combine(const Options& o) {
    if (o.output.empty()) {
        std::cerr << kTool << ": error: --combine needs an output file (-o)\n";
        return hdr::cli::kExitUsage;
    }
    if (auto r = hdr::cli::check_distinct_files(o.combine, "--combine"); !r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    if (auto f = hdr::cli::check_output_extension(
            o.output, {hdr::io::FileFormat::kExr, hdr::io::FileFormat::kRgbe});
        !f.ok()) {
        return hdr::cli::report_error(kTool, f.error());
    }
    if (auto r = hdr::cli::check_not_input(o.output, o.combine); !r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    std::vector<hdr::Image> parts;
    for (const std::string& f : o.combine) {
        auto im = hdr::io::read_image(f);
        if (!im.ok()) {
            return hdr::cli::report_error(kTool, im.error());
        }
        parts.push_back(std::move(*im));
    }
    auto out = hdr::render::combine_partial_renders(parts, o.combine);
    if (!out.ok()) {
        return hdr::cli::report_error(kTool, out.error());
    }
    hdr::io::WriteOptions w;
    w.half = false;
    if (auto r = hdr::io::write_image(o.output, *out, w); !r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    return hdr::cli::kExitOk;
}

// --json: the slab validation mode, R and T as JSON on stdout.
int run_slab(const Options& o, hdr::render::SceneKind kind) {
    if (kind != hdr::render::SceneKind::kSlab) {
        return hdr::cli::report_error(
            kTool,
            hdr::make_error(hdr::ErrorCode::kInvalidArgument,
                            "",
                            "--json is the slab validation mode (--scene slab)"));
    }
    hdr::render::SlabParams sp;
    sp.albedo = o.albedo;
    sp.tau = o.tau;
    sp.g = o.g;
    sp.n_rel = o.n_rel;
    sp.view_deg = o.view_deg;
    sp.spp = o.spp;
    sp.seed = o.seed;
    sp.threads = o.threads;
    sp.similarity = o.similarity;
    if (o.zoned) {
        sp.zoned_similarity = o.zoned_depth;
    }
    hdr::cli::ProgressPrinter progress(std::string(kTool) + ": slab", o.quiet);
    auto r = hdr::render::estimate_slab(sp, progress.callback());
    progress.finish();
    if (!r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    print_json(*r);
    return hdr::cli::kExitOk;
}

// The render's parameters from the flags other than --size.
void set_render_params(const Options& o, hdr::render::RenderParams* rp) {
    rp->spp = static_cast<int>(o.spp);
    rp->first_sample = o.first_sample;
    rp->seed = o.seed;
    rp->threads = o.threads;
    rp->refractive_nee = !o.no_refractive_nee;
    rp->single_wavelength = o.single_wavelength;
    rp->hero_after = o.hero_after;
    rp->depth_window = o.depth_window;
    rp->scene_label = scene_label(o);
    rp->noise_target = o.noise_target;
    rp->variance = !o.variance_output.empty();
    if (o.zoned) {
        rp->zoned_similarity = o.zoned_depth;
    }
    if (o.spp > (1 << 30)) {
        rp->spp = 0;  // rejected by validate()
    }
}

// Renders with progress on stderr (Ctrl-C stops without writing), then writes -o as floats
// (exact partial renders for --combine).
int render_and_write(const Options& o,
                     const hdr::render::Scene& scene,
                     const hdr::render::RenderParams& rp) {
    std::signal(SIGINT, on_sigint);
    hdr::cli::ProgressPrinter progress(std::string(kTool) + ": rendering", o.quiet);
    auto result = hdr::render::render(scene, rp, progress.callback(), &g_interrupted);
    progress.finish();
    if (!result.ok()) {
        return hdr::cli::report_error(kTool, result.error());
    }
    if (result->report.cancelled) {
        std::cerr << kTool << ": interrupted; no output written\n";
        return 128 + SIGINT;
    }
    if (!o.quiet) {
        std::cerr << kTool << ": " << result->report.to_string() << "\n";
        if (rp.noise_target > 0) {
            const auto& ts = result->tile_samples;
            const auto [lo, hi] = std::minmax_element(ts.begin(), ts.end());
            double mean = 0, worst = 0;
            for (size_t i = 0; i < ts.size(); ++i) {
                mean += ts[i];
                worst = std::max(worst, result->tile_errors[i]);
            }
            std::cerr << kTool << ": noise target " << rp.noise_target << ": " << *lo << ".." << *hi
                      << " spp per tile (mean " << mean / ts.size()
                      << "), largest estimated tile error " << worst << "\n";
        }
    }
    hdr::io::WriteOptions w;
    w.half = false;
    if (auto r = hdr::io::write_image(o.output, result->image, w); !r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    if (!o.variance_output.empty()) {
        if (auto r = hdr::io::write_image(o.variance_output, result->variance, w); !r.ok()) {
            return hdr::cli::report_error(kTool, r.error());
        }
    }
    return hdr::cli::kExitOk;
}

// A render of a built-in scene to -o.
int run_render(const Options& o, hdr::render::SceneKind kind) {
    if (o.output.empty()) {
        std::cerr << kTool << ": error: give an output file with -o (or --json for the slab)\n";
        return hdr::cli::kExitUsage;
    }
    hdr::render::RenderParams rp;
    auto size = hdr_render::parse_size(o.size);
    if (!size.ok()) {
        return hdr::cli::report_error(kTool, size.error());
    }
    std::tie(rp.width, rp.height) = *size;
    set_render_params(o, &rp);
    if (auto v = rp.validate(); !v.ok()) {
        return hdr::cli::report_error(kTool, v.error());
    }
    // Before any allocation: the image must fit in this machine's memory.
    if (auto m = hdr::cli::check_memory("--size " + o.size, rp.estimated_bytes()); !m.ok()) {
        return hdr::cli::report_error(kTool, m.error());
    }
    for (const std::string& out : {o.output, o.variance_output}) {
        if (out.empty()) {
            continue;
        }
        if (auto f = hdr::cli::check_output_extension(
                out, {hdr::io::FileFormat::kExr, hdr::io::FileFormat::kRgbe});
            !f.ok()) {
            return hdr::cli::report_error(kTool, f.error());
        }
    }
    auto scene = make_scene(o, kind, static_cast<float>(rp.width) / rp.height);
    if (!scene.ok()) {
        return hdr::cli::report_error(kTool, scene.error());
    }
    if (o.bssrdf) {
        // The medium's diffuse profile, from its cache file when there is one (profile_cache.h).
        hdr::render::ProfileParams pp;
        pp.paths = o.bssrdf_paths;
        pp.threads = o.threads;
        const auto& body = scene->body;
        const bool given = !o.bssrdf_table.empty();
        const std::string table =
            given ? o.bssrdf_table
                  : hdr_render::default_profile_path(
                        hdr::render::DiffuseProfile::fingerprint(*body.medium, body.ior, pp));
        auto profile =
            hdr_render::load_or_compute_profile(*body.medium, body.ior, pp, table, given, o.quiet);
        if (!profile.ok()) {
            return hdr::cli::report_error(kTool, profile.error());
        }
        rp.bssrdf = std::move(*profile);
    }
    return render_and_write(o, *scene, rp);
}

int run(const CLI::App& app, const Options& o) {
    const hdr_render::Mode mode = !o.combine.empty() ? hdr_render::Mode::kCombine
                                  : o.json           ? hdr_render::Mode::kSlab
                                                     : hdr_render::Mode::kImage;
    if (auto r = hdr_render::check_flags(app, mode, o.medium); !r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    // Every output checked before any work (a missing directory, an input): common/outputs.h.
    std::vector<std::string> inputs = o.combine;
    if (!o.bssrdf_table.empty()) {
        inputs.push_back(o.bssrdf_table);
    }
    if (!o.probe.empty()) {
        inputs.push_back(o.probe);
    }
    if (auto r = hdr::cli::check_outputs(
            {{"-o", o.output}, {"--variance-output", o.variance_output}}, inputs);
        !r.ok()) {
        return hdr::cli::report_error(kTool, r.error());
    }
    if (mode == hdr_render::Mode::kCombine) {
        return run_combine(o);
    }
    auto kind = hdr::render::parse_scene_kind(o.scene);
    if (!kind.ok()) {
        return hdr::cli::report_error(kTool, kind.error());
    }
    return mode == hdr_render::Mode::kSlab ? run_slab(o, *kind) : run_render(o, *kind);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Render media (milk, water, ice, or a Henyey-Greenstein test medium) inside a "
        "dielectric body under an HDR light probe, by spectral Monte Carlo radiative transfer; "
        "or validate against slab tables (--scene slab --json); or combine partial renders."};
    hdr::cli::init_app(app, kTool);
    Options o;
    app.add_option("--scene", o.scene, "milk-glass, sphere, box or slab");
    app.add_option("--medium", o.medium, "milk, water, ice or hg (--sigma-s/--sigma-a/--g)");
    app.add_option("--fat", o.fat, "milk: fat, weight-%");
    app.add_option("--protein", o.protein, "milk: protein, weight-%");
    app.add_option("--homogenization-mpa,--homogenization",
                   o.homogenization,
                   "milk: homogenisation pressure, MPa (negative: Frisvad's default sizes)");
    app.add_option("--phase", o.phase, "phase function of composed media: mie or hg");
    app.add_option("--sigma-s", o.sigma_s, "hg medium: scattering coefficient, 1/mm");
    app.add_option("--sigma-a", o.sigma_a, "hg medium: absorption coefficient, 1/mm");
    app.add_option("--ior", o.ior, "refractive index of the medium (0: from the medium model)");
    app.add_option("--probe", o.probe, "light probe (angular or lat-long); default: built-in sky");
    app.add_option("--probe-scale", o.probe_scale, "multiplies the probe's radiance");
    app.add_option("--spp", o.spp, "samples per pixel (slab: paths per quantity)");
    app.add_option("--first-sample",
                   o.first_sample,
                   "index of the first sample, to split a render across machines");
    app.add_option("--size", o.size, "image size WxH");
    app.add_option("--noise-target",
                   o.noise_target,
                   "stop each tile when its estimated relative luminance error reaches this "
                   "(e.g. 0.02), with --spp as the cap; 0: off (see README)");
    app.add_option("--variance-output",
                   o.variance_output,
                   "also write each pixel's estimated variance of its mean (RGB, float EXR or "
                   ".hdr); its square root is the pixel's standard error");
    app.add_option("--seed", o.seed, "random seed");
    hdr::cli::add_threads_option(app, &o.threads);
    app.add_option("-o,--output",
                   o.output,
                   "output image (.exr float or .hdr; both keep what --combine needs)");
    app.add_option("--combine",
                   o.combine,
                   "combine partial renders (weighted by their sample counts) into -o");
    app.add_flag("--json", o.json, "slab validation mode: print R and T as JSON");
    app.add_option("--albedo", o.albedo, "slab: single-scattering albedo");
    app.add_option("--tau", o.tau, "slab: optical thickness");
    app.add_option("--g", o.g, "slab and hg medium: Henyey-Greenstein asymmetry");
    app.add_option("--n-rel", o.n_rel, "slab: relative refractive index (1: no boundary)");
    app.add_option("--view-deg", o.view_deg, "slab: view (incidence) angle from the normal");
    app.add_flag("--similarity",
                 o.similarity,
                 "APPROXIMATION: similarity theory, sigma_s (1 - g) with isotropic scattering "
                 "(~1/(1-g) fewer events; exact only in the diffusive limit)");
    app.add_flag("--delta-m",
                 o.delta_m,
                 "APPROXIMATION: delta-M truncation of the Mie forward peak (sigma_s -> ~(1 - f) "
                 "sigma_s, ~1/(1 - f) fewer events); error table in the README");
    app.add_option("--delta-m-fraction",
                   o.delta_m_fraction,
                   "--delta-m: the truncated fraction f in [0, 0.99] (default 0.1: error < 1 % "
                   "on the README's slabs)");
    app.add_flag("--zoned-similarity",
                 o.zoned,
                 "APPROXIMATION: the exact medium within --zoned-depth of the boundary, "
                 "similarity theory deeper; its speed-up and error table: the README, \"Zoned "
                 "similarity\"");
    app.add_option("--zoned-depth",
                   o.zoned_depth,
                   "--zoned-similarity: the exact zone's depth D in transport mean free paths "
                   "1/(sigma_s (1 - g) + sigma_a) at the longest (default 8: error < 1 % on all "
                   "the README's slabs; 4 for weakly absorbing media such as milk)");
    app.add_flag("--bssrdf",
                 o.bssrdf,
                 "APPROXIMATION: render the medium as a BSSRDF, a diffuse profile from exact "
                 "half-space Monte Carlo (a few events per path instead of ~1500 in milk); error "
                 "and cost in the README");
    app.add_option("--bssrdf-paths",
                   o.bssrdf_paths,
                   "--bssrdf: half-space walks per wavelength for the profile (>= 16)");
    app.add_option("--bssrdf-table",
                   o.bssrdf_table,
                   "--bssrdf: the profile's cache file (read if it holds this medium's, else "
                   "computed and written); default ~/.cache/libhdr/diffuse-profile-KEY.txt");
    app.add_option("--glass-wall",
                   o.glass_wall,
                   "hold the medium in a glass (milk-glass: a tumbler; box, slab: a tank) with "
                   "this wall thickness, mm; exact nested dielectrics (README: Glass wall)");
    app.add_option("--glass-base", o.glass_base, "--glass-wall: the glass's bottom, mm");
    app.add_option("--glass-ior", o.glass_ior, "--glass-wall: the glass's refractive index");
    app.add_flag("--no-refractive-nee",
                 o.no_refractive_nee,
                 "no next-event estimation through the smooth boundary (to compare noise)");
    app.add_flag("--single-wavelength",
                 o.single_wavelength,
                 "one wavelength per path instead of hero-wavelength spectral MIS (unbiased; "
                 "cheaper per sample in dense chromatic media such as milk)");
    app.add_option("--hero-after",
                   o.hero_after,
                   "exact (unbiased): spectral MIS on a path's first K scattering events, its "
                   "hero wavelength alone after (fewer events per path in dense chromatic media; "
                   "efficiency: docs/measurements.md, #14 exact-mode efficiency)")
        ->check(hdr::cli::at_least(0))
        ->default_str("off");
    app.add_flag("--depth-window",
                 o.depth_window,
                 "exact (unbiased): roulette and splitting on a weight window around the path's "
                 "expected contribution (diffusion adjoint e^(-sigma_tr z)); efficiency: "
                 "docs/measurements.md, #14 exact-mode efficiency");
    hdr::cli::add_quiet_flag(app, &o.quiet);
    int exit_code = 0;
    if (!hdr::cli::parse(app, argc, argv, &exit_code)) {
        return exit_code;
    }
    const hdr::cli::ThreadLimit threads(kTool, o.threads, o.quiet);
    o.threads = threads.threads();
    return run(app, o);
}
