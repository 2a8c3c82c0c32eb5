#pragma once
// Numbers in messages and reports: six significant digits, printf's %g, the same text on every
// platform (iostream's defaults depend on the stream's state). Shared by the methods' messages
// and the command line's reports.
#include <cstdio>
#include <string>

namespace grains {

inline std::string six_digits(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", x);
    return buffer;
}

} // namespace grains
