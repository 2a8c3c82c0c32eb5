#pragma once
// The validation cases of the project as data: one registry that both the Catch2 tests
// (tests/validation/) and `grains validate` run, so that no case is written twice.
//
// A case runs real simulations and returns checks, each a measured value against a reference
// (a closed form, or another method's result), with the reference's source, a tolerance, and
// whether the measured value is inside it. The Catch2 test of a case runs it and requires every
// check to pass; `grains validate` runs it and tabulates the checks. A case also returns notes
// (figures worth reporting that are not asserted, e.g. how each method distributes the impulse
// in Newton's cradle).
//
// Cases that exist only as Catch2 tests (md's and ed's own validation under tests/solvers/)
// are not in this registry: `grains validate` runs them through the test program, by name
// (problems/validation/test_suites.hpp). Cases here are the cross-method ones
// (validation/cross/README.md).
//
// Each case has a `quick` variant (small, seconds; what CI and the default Catch2 suite run)
// and a `full` one (the statistics quoted in the README; hidden Catch2 tests tagged [long]).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace grains {

struct ValidationCheck {
    std::string quantity;  // what was measured
    std::string measured;  // formatted
    std::string reference; // formatted reference value
    std::string source;    // where the reference comes from
    std::string tolerance; // formatted, with its kind (relative, absolute, range)
    bool passed = false;
};

struct ValidationOutcome {
    std::vector<ValidationCheck> checks;
    std::vector<std::string> notes;
    // Files the case wrote (CSV of a convergence study…), for the report.
    std::vector<std::filesystem::path> files;

    bool passed() const;

    // |measured − reference| ≤ tolerance · |reference|.
    void relative(std::string quantity, double measured, double reference, double tolerance,
                  std::string source);
    // |measured − reference| ≤ tolerance.
    void absolute(std::string quantity, double measured, double reference, double tolerance,
                  std::string source);
    // low ≤ measured ≤ high.
    void within(std::string quantity, double measured, double low, double high, std::string source);
    // A yes/no property (a method refusing a scene with a reason, say).
    void holds(std::string quantity, bool value, std::string measured, std::string source);
};

enum class ValidationSize { quick, full };

struct ValidationContext {
    ValidationSize size = ValidationSize::quick;
    std::filesystem::path source_dir;  // the repository (scene files under validation/)
    std::filesystem::path scratch_dir; // run files and CSV go there
};

struct ValidationCase {
    std::string id;     // "cross/binary-collision"
    std::string title;  // one line
    std::string readme; // where the case is written up
    std::function<ValidationOutcome(const ValidationContext&)> run;
};

// Every case of the registry, in report order.
const std::vector<ValidationCase>& validation_cases();

// The case with this id; throws std::invalid_argument if there is none.
const ValidationCase& validation_case(const std::string& id);

// The repository the program was built from (GRAINS_SOURCE_DIR), for scene files.
std::filesystem::path built_source_dir();

} // namespace grains
