#include "problems/validation/test_suites.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace grains {

const std::vector<TestSuite>& test_suites() {
    static const std::vector<TestSuite> suites = {
        {"md",
         "md: binary collisions, Chung & Ooi tests 1–7, incline and rolling, elastic gas, energy "
         "balance, cohesion, determinism, failures",
         "validation/md/README.md",
         {"collision_test", "chung_ooi_normal_test", "chung_ooi_oblique_test",
          "chung_ooi_sweep_test", "incline_test", "gas_test", "energy_test", "cohesion_test",
          "determinism_test", "failures_test"}},
        {"ed",
         "ed: elastic gas, equations of state, Haff's law, rough binary collisions, bouncing ball",
         "validation/ed/README.md",
         {"ed_gas_test", "ed_collision_test", "ed_bounce_test", "event_driven_test"}},
    };
    return suites;
}

std::string test_spec(const TestSuite& suite, bool quick) {
    std::string spec;
    for (const std::string& f : suite.files) {
        spec += (spec.empty() ? "" : ",") + std::string("[#") + f + "]" + (quick ? "~[.]" : "");
    }
    return spec;
}

namespace {

// The value of attribute `name` in the tag that starts at `from` (up to the next '>').
std::string attribute(const std::string& xml, std::size_t from, const std::string& name) {
    const std::size_t end = xml.find('>', from);
    const std::string key = " " + name + "=\"";
    const std::size_t a = xml.find(key, from);
    if (a == std::string::npos || a > end) {
        return {};
    }
    const std::size_t b = xml.find('"', a + key.size());
    return xml.substr(a + key.size(), b - a - key.size());
}

std::string unescape(std::string s) {
    const std::pair<const char*, const char*> entities[] = {
        {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}, {"&amp;", "&"}};
    for (const auto& [from, to] : entities) {
        for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + 1)) {
            s.replace(p, std::char_traits<char>::length(from), to);
        }
    }
    return s;
}

std::string element_text(const std::string& xml, std::size_t from, std::size_t to,
                         const std::string& element) {
    const std::size_t a = xml.find("<" + element + ">", from);
    if (a == std::string::npos || a > to) {
        return {};
    }
    const std::size_t start = a + element.size() + 2;
    const std::size_t b = xml.find("</" + element + ">", start);
    std::string text = xml.substr(start, b - start);
    const std::size_t first = text.find_first_not_of(" \n\t");
    const std::size_t last = text.find_last_not_of(" \n\t");
    return first == std::string::npos ? "" : unescape(text.substr(first, last - first + 1));
}

} // namespace

std::vector<TestCaseResult> parse_catch_xml(const std::string& xml) {
    std::vector<TestCaseResult> results;
    for (std::size_t p = xml.find("<TestCase "); p != std::string::npos;
         p = xml.find("<TestCase ", p + 1)) {
        const std::size_t end = xml.find("</TestCase>", p);
        TestCaseResult r;
        r.name = unescape(attribute(xml, p, "name"));
        const std::size_t overall = xml.find("<OverallResult ", p);
        if (overall != std::string::npos && overall < end) {
            r.passed = attribute(xml, overall, "success") == "true";
            const std::string seconds = attribute(xml, overall, "durationInSeconds");
            r.seconds = seconds.empty() ? 0.0 : std::strtod(seconds.c_str(), nullptr);
        }
        const std::size_t failed = xml.find("<Expression success=\"false\"", p);
        if (failed != std::string::npos && failed < end) {
            const std::size_t close = xml.find("</Expression>", failed);
            r.failure = element_text(xml, failed, close, "Expanded") + " (" +
                        attribute(xml, failed, "filename") + ":" + attribute(xml, failed, "line") +
                        ")";
        } else if (!r.passed) {
            const std::size_t exception = xml.find("<Exception ", p);
            if (exception != std::string::npos && exception < end) {
                const std::size_t gt = xml.find('>', exception);
                const std::size_t lt = xml.find("</Exception>", gt);
                r.failure = "exception: " + unescape(xml.substr(gt + 1, lt - gt - 1));
            }
        }
        results.push_back(std::move(r));
    }
    return results;
}

TestSuiteResult run_test_suite(const std::filesystem::path& program, const TestSuite& suite,
                               bool quick, const std::filesystem::path& scratch_dir) {
    TestSuiteResult result;
    if (!std::filesystem::exists(program)) {
        result.error = "test program " + program.string() +
                       " not found (build the tests, or pass --tests PATH)";
        return result;
    }
    std::filesystem::create_directories(scratch_dir);
    const std::filesystem::path xml = scratch_dir / ("catch_" + suite.id + ".xml");
    const std::string command = "'" + program.string() + "' -# -r xml -d yes --order decl '" +
                                test_spec(suite, quick) + "' >'" + xml.string() + "' 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream in(xml);
    std::ostringstream text;
    text << in.rdbuf();
    result.cases = parse_catch_xml(text.str());
    result.ran = !result.cases.empty();
    if (!result.ran) {
        result.error = "the test program selected no test (exit status " + std::to_string(status) +
                       "; its output is in " + xml.string() + ")";
    }
    return result;
}

} // namespace grains
