// SPDX-License-Identifier: MIT
#pragma once

// Writing parsed values back as text, for the round trips of the text-format fuzz targets.

#include <cstdio>
#include <string>

namespace hdr::fuzz {

/// The shortest "%.17g" text of `v`: parsing it gives `v` back exactly.
inline std::string exact_decimal(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// A stack-file / manifest field as text that splits back into exactly `field`: double-quoted
/// unless it holds a quote (then it cannot hold a separator either, or it would not have come
/// out of the splitter, and is written bare). Returns false for a field no text can give.
inline bool quote_field(const std::string& field, std::string* out) {
    if (field.find('"') == std::string::npos) {
        *out = "\"" + field + "\"";
        return field.find('\n') == std::string::npos;
    }
    if (field.front() == '"' || field.find_first_of(" \t\r#\n") != std::string::npos) {
        return false;
    }
    *out = field;
    return true;
}

}  // namespace hdr::fuzz
