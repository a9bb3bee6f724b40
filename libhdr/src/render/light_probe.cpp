// SPDX-License-Identifier: MIT
#include "hdr/render/light_probe.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <new>
#include <numbers>

#include <tbb/parallel_for.h>

#include "hdr/core/format.h"

namespace hdr::render {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float lum(const float* p) {
    return luminance_rec709(p[0], p[1], p[2]);
}

// Bilinear lookup at image coordinates (s, t); lat-long maps wrap horizontally.
std::array<float, 3> bilinear(const Image& im, ProbeMapping m, float s, float t) {
    float x = s * im.width() - 0.5f;
    float y = t * im.height() - 0.5f;
    int x0 = static_cast<int>(std::floor(x));
    int y0 = static_cast<int>(std::floor(y));
    float fx = x - x0;
    float fy = y - y0;
    std::array<float, 3> out{0, 0, 0};
    for (int j = 0; j < 2; ++j) {
        int yy = std::clamp(y0 + j, 0, im.height() - 1);
        float wy = j == 0 ? 1.0f - fy : fy;
        for (int i = 0; i < 2; ++i) {
            int xx = x0 + i;
            if (m == ProbeMapping::kLatLong) {
                xx = (xx % im.width() + im.width()) % im.width();
            } else {
                xx = std::clamp(xx, 0, im.width() - 1);
            }
            float w = wy * (i == 0 ? 1.0f - fx : fx);
            const float* p = im.pixel(xx, yy);
            for (int c = 0; c < 3; ++c) {
                out[c] += w * p[c];
            }
        }
    }
    return out;
}

Result<void> check_shape(int w, int h, ProbeMapping m, const std::string& name) {
    if (m == ProbeMapping::kAngular && (w != h || w < 2)) {
        return make_error(ErrorCode::kUnsupported,
                          name,
                          "an angular-map light probe must be square, got " + std::to_string(w) +
                              "x" + std::to_string(h));
    }
    if (m == ProbeMapping::kLatLong && (w != 2 * h || h < 1)) {
        return make_error(ErrorCode::kUnsupported,
                          name,
                          "a lat-long light probe must be twice as wide as high, got " +
                              std::to_string(w) + "x" + std::to_string(h));
    }
    return {};
}

}  // namespace

const char* to_string(ProbeMapping m) {
    return m == ProbeMapping::kAngular ? "angular" : "lat-long";
}

Result<ProbeMapping> probe_mapping_from_shape(const Image& image, const std::string& name) {
    if (image.channels() < 3) {
        return make_error(
            ErrorCode::kUnsupported,
            name,
            "a light probe needs RGB channels, got " + std::to_string(image.channels()));
    }
    if (image.width() == image.height() && image.width() >= 2) {
        return ProbeMapping::kAngular;
    }
    if (image.width() == 2 * image.height() && image.height() >= 1) {
        return ProbeMapping::kLatLong;
    }
    return make_error(ErrorCode::kUnsupported,
                      name,
                      "not a light probe: " + std::to_string(image.width()) + "x" +
                          std::to_string(image.height()) +
                          " is neither square (angular map) nor 2:1 (lat-long map)");
}

Eigen::Vector2f direction_to_image(ProbeMapping m, const Eigen::Vector3f& d) {
    if (m == ProbeMapping::kAngular) {
        float len = std::sqrt(d.x() * d.x() + d.y() * d.y());
        if (len < 1e-7f) {
            return d.z() < 0.0f ? Eigen::Vector2f(0.5f, 0.5f) : Eigen::Vector2f(1.0f, 0.5f);
        }
        // Debevec's angular map: ρ = arccos(−D_z) / (2π √(D_x² + D_y²)).
        float rho = std::acos(std::clamp(-d.z(), -1.0f, 1.0f)) / (2.0f * kPi * len);
        return {0.5f + rho * d.x(), 1.0f - (0.5f + rho * d.y())};
    }
    float theta = std::acos(std::clamp(d.y(), -1.0f, 1.0f));
    float phi = std::atan2(d.x(), -d.z());
    float s = 0.5f + phi / (2.0f * kPi);
    return {s >= 1.0f ? s - 1.0f : s, theta / kPi};
}

bool image_to_direction(ProbeMapping m, const Eigen::Vector2f& st, Eigen::Vector3f* d) {
    if (m == ProbeMapping::kAngular) {
        float x = 2.0f * st.x() - 1.0f;
        float y = 1.0f - 2.0f * st.y();
        float r = std::sqrt(x * x + y * y);
        if (r > 1.0f) {
            return false;
        }
        float theta = kPi * r;
        float sr = r > 1e-7f ? std::sin(theta) / r : kPi;
        *d = Eigen::Vector3f(sr * x, sr * y, -std::cos(theta));
        return true;
    }
    float theta = kPi * st.y();
    float phi = 2.0f * kPi * (st.x() - 0.5f);
    float st_ = std::sin(theta);
    *d = Eigen::Vector3f(st_ * std::sin(phi), std::cos(theta), -st_ * std::cos(phi));
    return true;
}

float solid_angle_density(ProbeMapping m, const Eigen::Vector2f& st) {
    if (m == ProbeMapping::kAngular) {
        float x = 2.0f * st.x() - 1.0f;
        float y = 1.0f - 2.0f * st.y();
        float r = std::sqrt(x * x + y * y);
        if (r > 1.0f) {
            return 0.0f;
        }
        return r < 1e-6f ? 4.0f * kPi * kPi : 4.0f * kPi * std::sin(kPi * r) / r;
    }
    return 2.0f * kPi * kPi * std::sin(kPi * st.y());
}

Result<LightProbe> LightProbe::create(const Image& image,
                                      ProbeMapping mapping,
                                      const std::string& name) {
    if (image.channels() < 3) {
        return make_error(ErrorCode::kUnsupported, name, "a light probe needs RGB channels");
    }
    HDR_RETURN_IF_ERROR(check_shape(image.width(), image.height(), mapping, name));
    const int w = image.width();
    const int h = image.height();
    LightProbe p;
    p.mapping_ = mapping;
    p.image_ = Image(w, h, 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float* src = image.pixel(x, y);
            for (int c = 0; c < 3; ++c) {
                if (!std::isfinite(src[c]) || src[c] < 0.0f) {
                    return make_error(ErrorCode::kCorruptData,
                                      name,
                                      "pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                                          ") is negative or not finite");
                }
                p.image_.at(x, y, c) = src[c];
            }
        }
    }
    // Pixel weights: luminance × solid angle at the pixel centre. Angular-map pixels not wholly
    // inside the disc get weight 0 (they cover a vanishing solid angle around +Z); pdf() is 0
    // there too, so MIS hands those directions to the other strategy and nothing is biased.
    std::vector<double> weight(static_cast<size_t>(w) * h, 0.0);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            Eigen::Vector2f c((x + 0.5f) / w, (y + 0.5f) / h);
            if (mapping == ProbeMapping::kAngular) {
                bool inside = true;
                for (int k = 0; k < 4; ++k) {
                    float cx = 2.0f * (x + (k & 1)) / w - 1.0f;
                    float cy = 2.0f * (y + (k >> 1)) / h - 1.0f;
                    inside = inside && cx * cx + cy * cy <= 1.0f;
                }
                if (!inside) {
                    continue;
                }
            }
            weight[static_cast<size_t>(y) * w + x] =
                std::max(lum(p.image_.pixel(x, y)), 0.0f) * solid_angle_density(mapping, c);
        }
    }
    p.conditional_cdf_.assign(static_cast<size_t>(h) * (w + 1), 0.0);
    p.marginal_cdf_.assign(h + 1, 0.0);
    for (int y = 0; y < h; ++y) {
        double* cdf = &p.conditional_cdf_[static_cast<size_t>(y) * (w + 1)];
        for (int x = 0; x < w; ++x) {
            cdf[x + 1] = cdf[x] + weight[static_cast<size_t>(y) * w + x];
        }
        p.marginal_cdf_[y + 1] = p.marginal_cdf_[y] + cdf[w];
    }
    double total = p.marginal_cdf_[h];
    p.pixel_pdf_.assign(static_cast<size_t>(w) * h, 0.0f);
    if (total > 0.0) {
        for (size_t i = 0; i < weight.size(); ++i) {
            p.pixel_pdf_[i] = static_cast<float>(weight[i] / total);
        }
    }
    return p;
}

Result<LightProbe> LightProbe::create(const Image& image, const std::string& name) {
    HDR_ASSIGN_OR_RETURN(const ProbeMapping mapping, probe_mapping_from_shape(image, name));
    return create(image, mapping, name);
}

LightProbe LightProbe::constant(const std::array<float, 3>& rgb) {
    Image im(32, 16, 3);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 32; ++x) {
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) = rgb[c];
            }
        }
    }
    return std::move(create(im, ProbeMapping::kLatLong, "constant environment")).value();
}

int LightProbe::pixel_index(const Eigen::Vector3f& d) const {
    Eigen::Vector2f st = direction_to_image(mapping_, d);
    int x = std::clamp(static_cast<int>(st.x() * image_.width()), 0, image_.width() - 1);
    int y = std::clamp(static_cast<int>(st.y() * image_.height()), 0, image_.height() - 1);
    return y * image_.width() + x;
}

std::array<float, 3> LightProbe::eval(const Eigen::Vector3f& d) const {
    const float* p = image_.data().data() + static_cast<size_t>(pixel_index(d)) * 3;
    return {p[0], p[1], p[2]};
}

LightProbe::Sample LightProbe::sample(float u1, float u2) const {
    Sample s;
    const int w = image_.width();
    const int h = image_.height();
    double total = marginal_cdf_[h];
    if (!(total > 0.0)) {
        return s;
    }
    // Row by the marginal, then column by the row's conditional; the leftover fraction of
    // each uniform positions the point inside the pixel (stratification is kept).
    double target = u1 * total;
    int y =
        static_cast<int>(std::upper_bound(marginal_cdf_.begin() + 1, marginal_cdf_.end(), target) -
                         marginal_cdf_.begin()) -
        1;
    y = std::clamp(y, 0, h - 1);
    while (y > 0 && marginal_cdf_[y + 1] == marginal_cdf_[y]) {
        --y;
    }
    double row_w = marginal_cdf_[y + 1] - marginal_cdf_[y];
    float fy = static_cast<float>(std::clamp((target - marginal_cdf_[y]) / row_w, 0.0, 1.0));
    const double* cdf = &conditional_cdf_[static_cast<size_t>(y) * (w + 1)];
    double t2 = u2 * cdf[w];
    int x = static_cast<int>(std::upper_bound(cdf + 1, cdf + w + 1, t2) - cdf) - 1;
    x = std::clamp(x, 0, w - 1);
    double cell = cdf[x + 1] - cdf[x];
    if (!(cell > 0.0)) {
        return s;
    }
    float fx = static_cast<float>(std::clamp((t2 - cdf[x]) / cell, 0.0, 1.0));
    fx = std::min(fx, 0.99999f);
    fy = std::min(fy, 0.99999f);
    Eigen::Vector2f st((x + fx) / w, (y + fy) / h);
    if (!image_to_direction(mapping_, st, &s.direction)) {
        return s;
    }
    float jac = solid_angle_density(mapping_, st);
    if (!(jac > 0.0f)) {
        return s;
    }
    s.pdf = pixel_pdf_[static_cast<size_t>(y) * w + x] * static_cast<float>(w) * h / jac;
    const float* p = image_.pixel(x, y);
    s.radiance = {p[0], p[1], p[2]};
    return s;
}

float LightProbe::pdf(const Eigen::Vector3f& d) const {
    Eigen::Vector2f st = direction_to_image(mapping_, d);
    int idx = pixel_index(d);
    float pp = pixel_pdf_[static_cast<size_t>(idx)];
    if (pp == 0.0f) {
        return 0.0f;
    }
    float jac = solid_angle_density(mapping_, st);
    return jac > 0.0f ? pp * static_cast<float>(image_.width()) * image_.height() / jac : 0.0f;
}

std::array<double, 3> LightProbe::mean_radiance() const {
    std::array<double, 3> sum{0, 0, 0};
    const int w = image_.width();
    const int h = image_.height();
    // Each pixel's solid angle, integrated with a 4×4 sub-grid (the angular map's rim pixels
    // are partly outside the disc).
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double omega = 0.0;
            for (int j = 0; j < 4; ++j) {
                for (int i = 0; i < 4; ++i) {
                    Eigen::Vector2f st((x + (i + 0.5f) / 4) / w, (y + (j + 0.5f) / 4) / h);
                    omega += solid_angle_density(mapping_, st);
                }
            }
            omega /= 16.0 * w * h;
            const float* p = image_.pixel(x, y);
            for (int c = 0; c < 3; ++c) {
                sum[c] += omega * p[c];
            }
        }
    }
    for (double& v : sum) {
        v /= 4.0 * std::numbers::pi;
    }
    return sum;
}

int default_probe_width(int source_height, ProbeMapping to) {
    return to == ProbeMapping::kLatLong ? 2 * source_height : source_height;
}

uint64_t probe_conversion_bytes(ProbeMapping to, int width) {
    const uint64_t w = width > 0 ? static_cast<uint64_t>(width) : 0;
    const uint64_t h = to == ProbeMapping::kAngular ? w : w / 2;
    return w * h * 3 * sizeof(float);
}

Result<Image> convert_probe(
    const Image& probe, ProbeMapping from, ProbeMapping to, int width, const ProgressFn& progress) {
    if (probe.channels() < 3) {
        return make_error(ErrorCode::kUnsupported, "light probe", "needs RGB channels");
    }
    HDR_RETURN_IF_ERROR(check_shape(probe.width(), probe.height(), from, "light probe"));
    if (width < 2 || (to == ProbeMapping::kLatLong && width % 2 != 0)) {
        return make_error(
            ErrorCode::kInvalidArgument,
            "light probe",
            "output width must be >= 2 (and even for lat-long), got " + std::to_string(width));
    }
    const int ow = width;
    const int oh = to == ProbeMapping::kAngular ? width : width / 2;
    const int64_t max_width =
        static_cast<int64_t>(kMaxProbeUpsampling) * default_probe_width(probe.height(), to);
    if (width > max_width) {
        return make_error(ErrorCode::kInvalidArgument,
                          "light probe",
                          "output width " + std::to_string(width) + " (a " + std::to_string(ow) +
                              " x " + std::to_string(oh) + " " + to_string(to) + " map, " +
                              format_bytes(probe_conversion_bytes(to, width)) +
                              " as float RGB) is more than " + std::to_string(kMaxProbeUpsampling) +
                              "x the source's resolution, which adds no detail; at most " +
                              std::to_string(max_width) + " for this " +
                              std::to_string(probe.width()) + " x " +
                              std::to_string(probe.height()) + " probe");
    }
    // Sub-samples per output pixel edge: enough that they are no further apart than source
    // pixels (the source's linear resolution over the output's, angular maps counting their
    // diameter as 2π, lat-long heights as π), so the box average sees every source pixel.
    double src_per_rad = from == ProbeMapping::kAngular ? probe.width() / (2.0 * std::numbers::pi)
                                                        : probe.height() / std::numbers::pi;
    double dst_per_rad =
        to == ProbeMapping::kAngular ? ow / (2.0 * std::numbers::pi) : oh / std::numbers::pi;
    int n = std::clamp(static_cast<int>(std::ceil(2.0 * src_per_rad / dst_per_rad)), 2, 16);
    Image out;
    try {
        out = Image(ow, oh, 3);
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kInvalidArgument,
                          "light probe",
                          "cannot allocate the " + std::to_string(ow) + " x " + std::to_string(oh) +
                              " output (" + format_bytes(probe_conversion_bytes(to, width)) + ")");
    }
    // Progress: rows done, reported by whichever worker gets the lock (the callback is never
    // called concurrently with itself), at most every 1/256 of the rows.
    std::atomic<int> rows_done{0};
    std::mutex progress_mutex;
    const int report_every = std::max(1, oh / 256);
    tbb::parallel_for(0, oh, [&](int y) {
        for (int x = 0; x < ow; ++x) {
            std::array<double, 3> acc{0, 0, 0};
            int count = 0;
            for (int j = 0; j < n; ++j) {
                for (int i = 0; i < n; ++i) {
                    Eigen::Vector2f st((x + (i + 0.5f) / n) / ow, (y + (j + 0.5f) / n) / oh);
                    Eigen::Vector3f d;
                    if (!image_to_direction(to, st, &d)) {
                        continue;
                    }
                    Eigen::Vector2f src = direction_to_image(from, d.normalized());
                    auto v = bilinear(probe, from, src.x(), src.y());
                    for (int c = 0; c < 3; ++c) {
                        acc[c] += v[c];
                    }
                    ++count;
                }
            }
            for (int c = 0; c < 3; ++c) {
                out.at(x, y, c) = count > 0 ? static_cast<float>(acc[c] / count) : 0.0f;
            }
        }
        const int done = rows_done.fetch_add(1) + 1;
        if (progress && done % report_every == 0) {
            std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
            if (lock.owns_lock()) {
                progress(static_cast<double>(done) / oh);
            }
        }
    });
    if (progress) {
        progress(1.0);
    }
    return out;
}

}  // namespace hdr::render
