#pragma once
// Small text helpers shared by the command line's reports: numbers to 6 significant digits, and
// aligned "name   value" rows whose width counts characters, not UTF-8 bytes (ζ, τ_c, μ…).
#include "core/number_text.hpp"

#include <algorithm>
#include <ostream>
#include <string>

namespace grains::report_text {

inline std::string number(double x) {
    return six_digits(x);
}

// Code points in a UTF-8 string: every byte but the continuation bytes 10xxxxxx.
inline std::size_t width(const std::string& s) {
    std::size_t n = 0;
    for (unsigned char c : s) {
        n += (c & 0xC0) != 0x80;
    }
    return n;
}

inline void row(std::ostream& out, const std::string& name, const std::string& value,
                std::size_t column = 24) {
    // A name as long as the column or longer keeps one space before its value.
    out << "  " << name;
    for (std::size_t k = width(name); k < std::max(column, width(name) + 1); ++k) {
        out << ' ';
    }
    out << value << '\n';
}

} // namespace grains::report_text
