// SPDX-License-Identifier: MIT
#pragma once

/// An ordered key/value list carried by every image: header lines, exposure, primaries, view.
///
/// Use this for: information that travels with pixels between formats (`hdr-convert` keeps
/// what the target can hold). Keys are free-form strings; the well-known ones are the
/// `kMeta*` constants below, so that readers and writers of different formats agree.
/// A key may repeat (`add`), e.g. Radiance history lines; `set` replaces all entries of a key.

#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hdr {

/// Product of all EXPOSURE= values of a Radiance file (already divided out of the pixels).
inline constexpr std::string_view kMetaExposure = "exposure";
/// Chromaticities "xr yr xg yg xb yb xw yw" (Radiance PRIMARIES= order; EXR chromaticities).
inline constexpr std::string_view kMetaPrimaries = "primaries";
/// Radiance COLORCORR= "r g b" (cumulative).
inline constexpr std::string_view kMetaColorCorr = "colorcorr";
/// Pixel aspect ratio (height/width of a pixel, Radiance PIXASPECT=).
inline constexpr std::string_view kMetaPixAspect = "pixaspect";
/// Radiance VIEW= options, e.g. "-vtv -vh 45 -vv 45".
inline constexpr std::string_view kMetaView = "view";
/// The program that wrote the file.
inline constexpr std::string_view kMetaSoftware = "software";
/// A free header line (Radiance history/comment lines, EXR comments). May repeat.
inline constexpr std::string_view kMetaHeaderLine = "header_line";
/// Number of Monte Carlo samples per pixel an image holds (for combining partial renders).
inline constexpr std::string_view kMetaSampleCount = "sample_count";
/// ITU-T H.273 colour code points of display-encoded pixels, "primaries transfer matrix
/// full_range", e.g. "9 16 0 1" for BT.2100 PQ (PNG writes it as a cICP chunk).
inline constexpr std::string_view kMetaCicp = "cicp";

class Metadata {
public:
    using Entry = std::pair<std::string, std::string>;

    /// Replaces every entry of `key` with one entry `key = value`.
    void set(std::string_view key, std::string value);
    /// Appends `key = value`, keeping earlier entries of the same key.
    void add(std::string_view key, std::string value);
    /// Removes every entry of `key`.
    void erase(std::string_view key);

    /// The first value of `key`, or nullptr.
    const std::string* find(std::string_view key) const;
    /// All values of `key`, in order.
    std::vector<std::string> find_all(std::string_view key) const;
    /// The first value of `key` parsed as a double (whole string must parse), or nullopt.
    std::optional<double> get_double(std::string_view key) const;

    bool contains(std::string_view key) const { return find(key) != nullptr; }

    const std::vector<Entry>& entries() const { return entries_; }

    bool empty() const { return entries_.empty(); }

    size_t size() const { return entries_.size(); }

    bool operator==(const Metadata&) const = default;

private:
    std::vector<Entry> entries_;
};

std::ostream& operator<<(std::ostream& os, const Metadata& m);

}  // namespace hdr
