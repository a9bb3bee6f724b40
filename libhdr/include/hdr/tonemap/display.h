// SPDX-License-Identifier: MIT
#pragma once

/// Shared pieces of tone reproduction: the display (primaries and transfer function), the
/// handling of bad input pixels, and the histogram/curve records every operator reports.
///
/// Use this for: choosing the display the values are encoded for (sRGB, Display P3, or the
/// ITU-R BT.2100 HDR systems PQ and HLG, or a pure gamma), decoding them again (tests, plots),
/// and reading an operator's report. Not for: the operators themselves (`linear.h`,
/// `ward_histogram.h`).
///
/// HDR displays: with kPq or kHlg a display value v in [0, 1] asks the display for the light
/// F = black_luminance + (peak_luminance - black_luminance) v (cd/m², per channel), which is
/// what Ward's operator computes (it sets the two from its ld_min and ld_max). PQ encodes F
/// absolutely (SMPTE ST 2084, BT.2100 Table 4: E' = PQ(F / 10000)); HLG relative to the
/// display's nominal peak L_W = peak_luminance, by inverting the BT.2100 HLG EOTF with a zero
/// black level: the OOTF F = L_W Y_S^(γ-1) E_S with γ = 1.2 + 0.42 log10(L_W / 1000) (BT.2100
/// Table 5, note 5f), then the OETF E' = sqrt(3 E) up to E = 1/12, a ln(12 E - b) + c above.
///
/// Every tone-mapping operator in `hdr::tonemap` returns an `Image` of *encoded display
/// values* in [0, 1]: the linear display value v (fraction of display white, after the
/// operator and gamut handling) passed through the transfer function chosen here. Write it with
/// `io::write_image` (8 or 16 bits) or hand it to a frame buffer as is. Choose
/// `TransferFunction::kLinear` to get v itself.

#include <array>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/metadata.h"

namespace hdr::tonemap {

/// How linear display values v in [0, 1] are encoded.
enum class TransferFunction {
    kSrgb,    ///< IEC 61966-2-1 sRGB: 12.92 v below 0.0031308, else 1.055 v^(1/2.4) - 0.055
    kGamma,   ///< pure power law v^(1/gamma)
    kLinear,  ///< no encoding: v itself
    kPq,      ///< ITU-R BT.2100 PQ (SMPTE ST 2084) of the absolute display light (see above)
    kHlg,     ///< ITU-R BT.2100 HLG, the inverse of its EOTF for the display's peak (see above)
};

/// The display's primaries (all with a D65 white). Our pixels are Rec.709; other primaries
/// get the pixel's colour converted by the matrix of `rec709_to`.
enum class DisplayPrimaries {
    kRec709,     ///< ITU-R BT.709 / sRGB
    kDisplayP3,  ///< SMPTE EG 432-1 P3 with D65 (Display P3)
    kRec2020,    ///< ITU-R BT.2020 / BT.2100
};

/// Output encoding options shared by every operator.
struct DisplayParams {
    TransferFunction transfer = TransferFunction::kSrgb;
    /// Exponent for `kGamma` (display gamma, e.g. 2.2); must be in [0.2, 10].
    double gamma = 2.2;
    DisplayPrimaries primaries = DisplayPrimaries::kRec709;
    /// kPq, kHlg: display light at v = 1 and v = 0, cd/m² (Ward's operator uses its ld_max and
    /// ld_min instead). 0 <= black < peak <= 10000.
    double peak_luminance = 1000.0;
    double black_luminance = 0.0;

    Result<void> validate() const;
};

/// Chromaticities "xr yr xg yg xb yb xw yw" of `p`, in the order of kMetaPrimaries.
std::array<double, 8> chromaticities(DisplayPrimaries p);

/// Row-major 3x3 matrix from linear Rec.709 RGB to linear RGB of `p` (same D65 white), from the
/// chromaticities (SMPTE RP 177 normalised primary matrices). Rec.709 -> BT.2020 agrees with
/// ITU-R BT.2087 Table 1 to its four decimals (tests/tonemap/display_test.cpp).
std::array<double, 9> rec709_to(DisplayPrimaries p);

/// BT.2100 PQ: signal E' in [0, 1] for display light `cd_m2` (0..10000 cd/m², clamped).
double pq_encode(double cd_m2);
/// Its inverse, the PQ EOTF: display light in cd/m² for signal E'.
double pq_decode(double signal);
/// BT.2100 HLG OETF: signal E' for normalised scene light E in [0, 1] (clamped).
double hlg_oetf(double e);
/// Its inverse.
double hlg_inverse_oetf(double signal);
/// BT.2100 HLG system gamma for a display of nominal peak `peak_cd_m2`:
/// 1.2 + 0.42 log10(L_W / 1000).
double hlg_system_gamma(double peak_cd_m2);

/// The image metadata describing an encoding, for the writers: kMetaPrimaries (the
/// chromaticities, which EXR stores as its chromaticities attribute) and kMetaCicp (ITU-T
/// H.273 code points "primaries transfer 0 1", which PNG stores as its cICP chunk) where
/// H.273 has the transfer function: sRGB 13, PQ 16, HLG 18, linear 8, gamma 2.2 4, gamma 2.8 5.
void describe_encoding(const DisplayParams& display, Metadata* meta);

/// Encodes one linear display value (clamped to [0, 1] first) of a grey pixel (HLG's OOTF
/// depends on the pixel's luminance, which for grey is v's light). Exact (no table); the
/// operators use a table-driven version that agrees to within 2e-6.
double encode_display(double v, const DisplayParams& display);

/// Inverse of `encode_display` on [0, 1].
double decode_display(double e, const DisplayParams& display);

/// Counts of input pixels that are not valid radiance, each pixel in one category (the first
/// that applies: non-finite, clamped, negative). Such channels are fixed before any arithmetic
/// and never reach the output: +infinity is clamped to the largest finite colour value of the
/// image (a highlight beyond the file's range stays the brightest thing in the picture, not a
/// black hole; 0 if the image has no finite positive value), NaN and -infinity are replaced
/// by 0, negative values by 0.
struct InputFaults {
    size_t negative_pixels = 0;   ///< pixels with a finite channel < 0 (and no other fault)
    size_t nonfinite_pixels = 0;  ///< pixels with a NaN or -inf channel: replaced by 0
    size_t clamped_pixels = 0;    ///< pixels with a +inf channel (and no NaN/-inf): clamped
    double clamped_to = 0.0;      ///< the value +inf was clamped to (when clamped_pixels > 0)

    size_t total() const { return negative_pixels + nonfinite_pixels + clamped_pixels; }

    /// "2 +inf pixels clamped to 645120, 1 NaN/-inf pixel replaced by 0, 3 negative pixels
    /// replaced by 0" (the parts that are not zero; "no bad pixels" when none).
    std::string to_string() const;
};

/// A histogram of natural-log luminance with uniform bins over [log_min, log_max].
/// The luminance unit is the operator's (cd/m² for Ward, relative for linear).
struct LogHistogram {
    double log_min = 0.0;        ///< ln of the lower edge of bin 0
    double log_max = 0.0;        ///< ln of the upper edge of the last bin
    std::vector<double> counts;  ///< (weighted) sample count per bin

    double bin_width() const {
        return counts.empty() ? 0.0 : (log_max - log_min) / static_cast<double>(counts.size());
    }

    double total() const;
};

/// One point of a tone curve: world luminance -> linear display value v in [0, 1] (before the
/// transfer function). For Ward, `display_luminance` = ld_min + (ld_max - ld_min) v in cd/m².
struct CurvePoint {
    double world = 0.0;
    double display_value = 0.0;
    double display_luminance = 0.0;
};

std::ostream& operator<<(std::ostream& os, const InputFaults& f);

}  // namespace hdr::tonemap
