#pragma once
// `grains validate [--quick] [--out DIR]`: every validation case of the project, one report.
//
// Two sources, one table (docs/user-guide.md, "grains validate"):
//   - the registry of problems/validation/validation_case.hpp (the cross-method cases), run in
//     this process; each check is a row with its reference and source, measured value,
//     tolerance, pass or fail;
//   - the Catch2 suites of problems/validation/test_suites.hpp (md's and ed's own cases), run
//     through the test program; each test case is a row, its figures in the suite's README.
// --quick runs the registry's quick variants and the suites without their hidden [long] tests
// (what CI runs, a few minutes); the full run adds both. DIR/validation.md and
// DIR/validation.html hold the report, with the force-chain picture of the last frame of each
// method's runs in a case and the profile plots of its runs with profiles
// (problems/cli/validate_pictures.hpp; none, and a note, without Python's h5py and matplotlib).
// The exit code is 0 if every row passed, 3 if any failed.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace grains {

struct ValidateCommand {
    bool quick = false;
    std::filesystem::path directory = "validation-report";
    std::filesystem::path source_dir;        // default: the tree the program was built from
    std::filesystem::path tests_program;     // default: beside the program, tests/grains_tests
    std::vector<std::string> only;           // case or suite ids to run (default: all)
    std::string python = "/usr/bin/python3"; // draws the report's pictures
};

int validate_command(const ValidateCommand& command, std::ostream& out);

// Where the test program is looked for when --tests is not given: <dir of argv[0]>/tests/
// grains_tests (the build tree's layout), then the build tree this program was built in.
std::filesystem::path default_tests_program();

} // namespace grains
