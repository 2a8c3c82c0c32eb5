#pragma once
// The whole text of a file written by a run (its report, its standard output), for tests that
// look for lines in it; empty if the file does not exist.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace grains::test {

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

} // namespace grains::test
