// SPDX-License-Identifier: MIT
#pragma once

// mie-props is a thin dispatcher over "modes": each mode owns its flags and its run(). To add
// one (e.g. --medium), write <name>_mode.cpp implementing Mode and add its factory to the
// list in main.cpp. Exactly one mode must be selected by the command line.

#include <complex>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mie_props {

/// Flags shared by every mode.
struct CommonArgs {
    bool json = false;
    std::vector<double> angles_deg;  ///< --angles, degrees
    bool quiet = false;              ///< -q/--quiet: no progress or notes on stderr
    int threads = 0;                 ///< --threads, capped at the hardware (0: all cores)
};

class Mode {
public:
    virtual ~Mode() = default;
    /// Short usage line of the mode, shown when no or several modes are selected.
    virtual std::string usage() const = 0;
    /// Adds this mode's flags to the app.
    virtual void add_options(CLI::App& app) = 0;
    /// Whether any of this mode's flags was given.
    virtual bool selected() const = 0;
    /// Runs the mode; returns the process exit code (hdr::cli::ExitCode).
    virtual int run(const CommonArgs& common) = 0;
};

std::unique_ptr<Mode> make_size_parameter_mode();  // --m --x
std::unique_ptr<Mode> make_physical_mode();        // --n-medium --n-particle --radius-um ...
std::unique_ptr<Mode> make_medium_mode();          // --medium milk|water|ice (medium_mode.cpp)

/// A double as a JSON number (17 significant digits; NaN/inf never reach here).
inline std::string json_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// [re, im] as a JSON array.
inline std::string json_complex(std::complex<double> z) {
    return "[" + json_number(z.real()) + ", " + json_number(z.imag()) + "]";
}

}  // namespace mie_props
