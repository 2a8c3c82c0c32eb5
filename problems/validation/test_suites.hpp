#pragma once
// The validation cases that live as Catch2 tests (md's and ed's own, under tests/solvers/), and
// how `grains validate` runs them: through the test program the build makes
// (build/<preset>/tests/grains_tests), selected by source file with Catch2's filename tags
// (`-#` gives every test the tag [#<file stem>]), reported with its XML reporter, one row per
// test case with its pass or fail and, for a failure, the first failed expression.
//
// Why the test program and not a copy of the cases: the tests are the cases (scene files,
// measurement, tolerance, written up in each README); running them is the only way for the
// report to say what the tests say. The files of a suite are listed here; a test file added to
// md's or ed's validation is added to its list. Quick runs exclude the hidden tests ([.], the
// [long] statistics); full runs include them.
#include <filesystem>
#include <string>
#include <vector>

namespace grains {

struct TestSuite {
    std::string id;                 // "md", "ed"
    std::string title;              // one line
    std::string readme;             // where the cases are written up
    std::vector<std::string> files; // test file stems, e.g. "collision_test"
};

const std::vector<TestSuite>& test_suites();

// Catch2's test spec selecting a suite's tests: "[#a],[#b]" (full) or "[#a]~[.],[#b]~[.]"
// (quick: hidden tests left out).
std::string test_spec(const TestSuite& suite, bool quick);

struct TestCaseResult {
    std::string name;
    bool passed = false;
    double seconds = 0.0;
    std::string failure; // the first failed expression, expanded, with its file and line
};

struct TestSuiteResult {
    bool ran = false;  // the test program could be run
    std::string error; // why not
    std::vector<TestCaseResult> cases;
};

// Runs `program` on the suite's spec and parses its XML report.
TestSuiteResult run_test_suite(const std::filesystem::path& program, const TestSuite& suite,
                               bool quick, const std::filesystem::path& scratch_dir);

// Parses the output of Catch2 v2's XML reporter (exposed for the tests).
std::vector<TestCaseResult> parse_catch_xml(const std::string& xml);

} // namespace grains
