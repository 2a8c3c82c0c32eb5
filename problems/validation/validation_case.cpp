#include "problems/validation/validation_case.hpp"

#include "problems/cli/report_text.hpp"
#include "problems/validation/cross_cases.hpp"

#include <cmath>
#include <stdexcept>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

} // namespace

bool ValidationOutcome::passed() const {
    if (checks.empty()) {
        return false;
    }
    for (const ValidationCheck& c : checks) {
        if (!c.passed) {
            return false;
        }
    }
    return true;
}

void ValidationOutcome::relative(std::string quantity, double measured, double reference,
                                 double tolerance, std::string source) {
    const bool ok = std::abs(measured - reference) <= tolerance * std::abs(reference);
    checks.push_back({std::move(quantity), g(measured), g(reference), std::move(source),
                      "relative " + g(tolerance) + " (measured " +
                          g(std::abs(measured - reference) / std::abs(reference)) + ")",
                      ok});
}

void ValidationOutcome::absolute(std::string quantity, double measured, double reference,
                                 double tolerance, std::string source) {
    const bool ok = std::abs(measured - reference) <= tolerance;
    checks.push_back(
        {std::move(quantity), g(measured), g(reference), std::move(source),
         "absolute " + g(tolerance) + " (measured " + g(std::abs(measured - reference)) + ")", ok});
}

void ValidationOutcome::within(std::string quantity, double measured, double low, double high,
                               std::string source) {
    const bool ok = measured >= low && measured <= high;
    checks.push_back({std::move(quantity), g(measured), "[" + g(low) + ", " + g(high) + "]",
                      std::move(source), "range", ok});
}

void ValidationOutcome::holds(std::string quantity, bool value, std::string measured,
                              std::string source) {
    checks.push_back(
        {std::move(quantity), std::move(measured), "yes", std::move(source), "—", value});
}

const std::vector<ValidationCase>& validation_cases() {
    static const std::vector<ValidationCase> cases = cross_cases();
    return cases;
}

const ValidationCase& validation_case(const std::string& id) {
    for (const ValidationCase& c : validation_cases()) {
        if (c.id == id) {
            return c;
        }
    }
    throw std::invalid_argument("no validation case '" + id + "'");
}

std::filesystem::path built_source_dir() {
    return GRAINS_SOURCE_DIR;
}

} // namespace grains
