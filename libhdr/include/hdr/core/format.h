// SPDX-License-Identifier: MIT
#pragma once

/// Number formatting for error messages and reports (the same "%g"-like output everywhere).

#include <cstdint>
#include <sstream>
#include <string>

namespace hdr {

/// `v` with `significant_digits` significant digits in the shortest of fixed or scientific
/// notation, as `std::ostream` prints it with that precision (e.g. 0.1, 1e-06, 3.14159).
inline std::string format_number(double v, int significant_digits = 6) {
    std::ostringstream os;
    os.precision(significant_digits);
    os << v;
    return os.str();
}

/// A byte count for messages, in powers of 1000 as `df -H` and file managers show it, with
/// 2 or 3 significant digits: "512 B", "9.6 GB", "120 GB".
inline std::string format_bytes(uint64_t bytes) {
    static const char* const kUnits[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
    double v = static_cast<double>(bytes);
    int unit = 0;
    while (v >= 999.5 && unit < 6) {
        v /= 1000.0;
        ++unit;
    }
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os.precision(unit == 0 || v >= 99.95 ? 0 : 1);
    os << v << " " << kUnits[unit];
    return os.str();
}

}  // namespace hdr
