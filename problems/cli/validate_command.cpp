#include "problems/cli/validate_command.hpp"

#include "problems/cli/report_text.hpp"
#include "problems/cli/validate_pictures.hpp"
#include "problems/report/report_document.hpp"
#include "problems/validation/test_suites.hpp"
#include "problems/validation/validation_case.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <stdexcept>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

bool selected(const ValidateCommand& command, const std::string& id) {
    return command.only.empty() ||
           std::find(command.only.begin(), command.only.end(), id) != command.only.end();
}

} // namespace

std::filesystem::path default_tests_program() {
    std::error_code error;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
    if (!error) {
        const std::filesystem::path beside = self.parent_path() / "tests" / "grains_tests";
        if (std::filesystem::exists(beside)) {
            return beside;
        }
    }
    return std::filesystem::path(GRAINS_BINARY_DIR) / "tests" / "grains_tests";
}

int validate_command(const ValidateCommand& command, std::ostream& out) {
    for (const std::string& id : command.only) {
        bool known = false;
        std::string ids;
        for (const ValidationCase& c : validation_cases()) {
            known = known || c.id == id;
            ids += (ids.empty() ? "" : ", ") + c.id;
        }
        for (const TestSuite& s : test_suites()) {
            known = known || s.id == id;
            ids += ", " + s.id;
        }
        if (!known) {
            throw std::invalid_argument("validate --only: no case or suite '" + id +
                                        "' (available: " + ids + ")");
        }
    }
    const auto start = std::chrono::steady_clock::now();
    ValidationContext context;
    context.size = command.quick ? ValidationSize::quick : ValidationSize::full;
    context.source_dir = command.source_dir.empty() ? built_source_dir() : command.source_dir;
    context.scratch_dir = command.directory / "runs";
    std::filesystem::create_directories(context.scratch_dir);

    ReportDocument doc; // the details, after the summary table
    doc.paragraph("Every validation case of the project: the cross-method cases of "
                  "validation/cross/ (run here, one row per check) and the Catch2 suites of md and "
                  "ed (run through the test program, one row per test case; their references, "
                  "tolerances and measured figures are in each suite's README). " +
                  std::string(command.quick
                                  ? "Quick run: small variants, hidden [long] tests left out."
                                  : "Full run: the statistics of the READMEs, [long] tests in."));
    std::size_t rows = 0, failures = 0;
    std::vector<std::vector<std::string>> summary;
    // The pictures of the cases' runs (problems/cli/validate_pictures.hpp), when Python can draw.
    const bool pictures = can_draw_pictures(command.python);
    if (!pictures) {
        doc.paragraph("No pictures: " + command.python +
                      " with h5py and matplotlib is needed for the force chains and profiles.");
    }

    for (const ValidationCase& c : validation_cases()) {
        if (!selected(command, c.id)) {
            continue;
        }
        out << "  " << c.id << " … " << std::flush;
        const auto t0 = std::chrono::steady_clock::now();
        const auto written = std::filesystem::file_time_type::clock::now();
        ValidationOutcome o;
        std::string error;
        try {
            o = c.run(context);
        } catch (const std::exception& e) {
            error = e.what();
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        doc.heading(2, c.id + ": " + c.title);
        doc.paragraph("Written up in " + c.readme + ". " + g(seconds) + " s.");
        std::vector<std::vector<std::string>> table;
        for (const ValidationCheck& k : o.checks) {
            table.push_back({k.quantity, k.reference, k.source, k.measured, k.tolerance,
                             k.passed ? "pass" : "FAIL"});
            ++rows;
            failures += k.passed ? 0 : 1;
        }
        if (!error.empty()) {
            table.push_back({"the case ran", "yes", "", "no: " + error, "", "FAIL"});
            ++rows;
            ++failures;
        }
        doc.table({"check", "reference", "source", "measured", "tolerance", "result"}, table);
        for (const std::string& note : o.notes) {
            doc.paragraph(note);
        }
        if (pictures) {
            case_pictures(command.python, c.id, runs_written_since(context.scratch_dir, written),
                          command.directory, doc);
        }
        const bool passed = error.empty() && o.passed();
        summary.push_back(
            {c.id, passed ? "pass" : "FAIL", std::to_string(o.checks.size()), g(seconds)});
        out << (passed ? "pass" : "FAIL") << " (" << g(seconds) << " s)"
            << (error.empty() ? "" : ": " + error) << '\n';
    }

    const std::filesystem::path program =
        command.tests_program.empty() ? default_tests_program() : command.tests_program;
    for (const TestSuite& s : test_suites()) {
        if (!selected(command, s.id)) {
            continue;
        }
        out << "  " << s.id << " (Catch2: " << program.string() << ") … " << std::flush;
        const auto t0 = std::chrono::steady_clock::now();
        const TestSuiteResult r = run_test_suite(program, s, command.quick, context.scratch_dir);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        doc.heading(2, s.id + ": " + s.title);
        doc.paragraph(
            "Catch2 tests of " + std::to_string(s.files.size()) + " files under tests/solvers/" +
            s.id + "/, run with the spec '" + test_spec(s, command.quick) +
            "'. References, tolerances and figures: " + s.readme + ". " + g(seconds) + " s.");
        std::vector<std::vector<std::string>> table;
        std::size_t failed = 0;
        for (const TestCaseResult& t : r.cases) {
            table.push_back({t.name, g(t.seconds), t.passed ? "pass" : "FAIL: " + t.failure});
            failed += t.passed ? 0 : 1;
        }
        if (!r.ran) {
            table.push_back({"the suite ran", "", "FAIL: " + r.error});
            failed = 1;
        }
        rows += std::max<std::size_t>(r.cases.size(), 1);
        failures += failed;
        doc.table({"test case", "seconds", "result"}, table);
        summary.push_back(
            {s.id, failed == 0 ? "pass" : "FAIL", std::to_string(r.cases.size()), g(seconds)});
        out << (failed == 0 ? "pass" : "FAIL") << " (" << r.cases.size() << " tests, " << g(seconds)
            << " s)" << (r.ran ? "" : ": " + r.error) << '\n';
    }

    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ReportDocument report;
    report.heading(1, std::string("grains validate") + (command.quick ? " --quick" : ""));
    report.paragraph(std::to_string(rows - failures) + " of " + std::to_string(rows) +
                     " checks passed in " + g(total) + " s.");
    report.table({"case or suite", "result", "checks or tests", "seconds"}, summary);
    report.append(doc);
    std::ofstream(command.directory / "validation.md") << report.markdown();
    std::ofstream(command.directory / "validation.html") << report.html("grains validate");
    out << (failures == 0
                ? "all " + std::to_string(rows) + " checks passed"
                : std::to_string(failures) + " of " + std::to_string(rows) + " checks FAILED")
        << " (" << g(total) << " s); report: " << (command.directory / "validation.md").string()
        << '\n';
    return failures == 0 ? 0 : 3;
}

} // namespace grains
