// grains compare (problems/compare/), the report document, and the parsing of Catch2's XML that
// grains validate relies on (problems/validation/test_suites.hpp).
#include "problems/compare/compare.hpp"
#include "problems/compare/run_measures.hpp"
#include "problems/report/report_document.hpp"
#include "problems/validation/test_suites.hpp"
#include "solvers/registry.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <unistd.h>

using grains::test::read_text;

namespace {

using namespace grains;

std::filesystem::path fresh_directory(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_compare_" + std::to_string(getpid())) / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

} // namespace

TEST_CASE("base64 follows RFC 4648's test vectors", "[problems][compare]") {
    CHECK(base64("") == "");
    CHECK(base64("f") == "Zg==");
    CHECK(base64("fo") == "Zm8=");
    CHECK(base64("foo") == "Zm9v");
    CHECK(base64("foob") == "Zm9vYg==");
    CHECK(base64("fooba") == "Zm9vYmE=");
    CHECK(base64("foobar") == "Zm9vYmFy");
}

TEST_CASE("a report renders to Markdown and to escaped, self-contained HTML",
          "[problems][compare]") {
    const std::filesystem::path dir = fresh_directory("document");
    {
        std::ofstream png(dir / "a.png", std::ios::binary);
        png << "PNGDATA";
    }
    ReportDocument doc;
    doc.heading(2, "a < b");
    doc.table({"x", "y"}, {{"1|2", "3"}});
    doc.image(dir / "a.png", "plot");
    const std::string md = doc.markdown();
    CHECK(md.find("## a < b") != std::string::npos);
    CHECK(md.find("| 1\\|2 | 3 |") != std::string::npos);
    CHECK(md.find("![plot](a.png)") != std::string::npos);
    const std::string html = doc.html("t");
    CHECK(html.find("<h2>a &lt; b</h2>") != std::string::npos);
    CHECK(html.find("data:image/png;base64," + base64("PNGDATA")) != std::string::npos);
}

TEST_CASE("Catch2's XML report is read case by case, with the first failed expression",
          "[problems][validate]") {
    const std::string xml = R"(<?xml version="1.0" encoding="UTF-8"?>
<Catch name="grains_tests">
  <Group name="grains_tests">
    <TestCase name="md collision: a &amp; b" tags="[#collision_test]" filename="c.cpp" line="3">
      <OverallResult success="true" durationInSeconds="0.25"/>
    </TestCase>
    <TestCase name="md gas: energy" filename="g.cpp" line="9">
      <Expression success="false" type="CHECK" filename="g.cpp" line="12">
        <Original>
          x &lt; 1
        </Original>
        <Expanded>
          2.0 &lt; 1
        </Expanded>
      </Expression>
      <OverallResult success="false" durationInSeconds="1.5"/>
    </TestCase>
  </Group>
</Catch>
)";
    const std::vector<TestCaseResult> r = parse_catch_xml(xml);
    REQUIRE(r.size() == 2);
    CHECK(r[0].name == "md collision: a & b");
    CHECK(r[0].passed);
    CHECK(r[0].seconds == 0.25);
    CHECK_FALSE(r[1].passed);
    CHECK(r[1].failure == "2.0 < 1 (g.cpp:12)");
    // Every file a suite names exists, so that no case drops out of `grains validate` unseen.
    for (const TestSuite& suite : test_suites()) {
        for (const std::string& file : suite.files) {
            INFO(suite.id << ": " << file);
            CHECK(std::filesystem::exists(std::filesystem::path(GRAINS_SOURCE_DIR) /
                                          "tests/solvers" / suite.id / (file + ".cpp")));
        }
    }
    const TestSuite& md = test_suites().front();
    CHECK(test_spec(md, true).find("[#collision_test]~[.]") != std::string::npos);
    CHECK(test_spec(md, false).find("~[.]") == std::string::npos);
}

TEST_CASE("ed says why it cannot run a grain resting on a plane, and runs it with the TC model",
          "[problems][compare]") {
    const AnyScene any = read_scene_file(std::filesystem::path(GRAINS_SOURCE_DIR) /
                                         "validation/cross/incline_2d.toml");
    const Scene<2>& scene = std::get<Scene<2>>(any);
    CHECK(cannot_run<2>("md", scene).empty());
    CHECK(cannot_run<2>("cd", scene).empty());
    CHECK_THAT(cannot_run<2>("ed", scene), Catch::Contains("inelastic collapse"));
    Scene<2> tc = scene;
    tc.ed.tc = 1e-3;
    CHECK(cannot_run<2>("ed", tc).empty());
    Scene<2> lifted = scene;
    lifted.initial.position[0].y() += 0.1; // not touching: a bounce, which ed runs
    CHECK(cannot_run<2>("ed", lifted).empty());
    Scene<2> no_step = scene;
    no_step.cd.timestep = 0.0;
    CHECK_THAT(cannot_run<2>("cd", no_step), Catch::Contains("timestep"));
}

TEST_CASE("grains compare: the head-on collision with md, cd and ed, and a method that cannot run",
          "[problems][compare]") {
    const std::filesystem::path dir = fresh_directory("head_on");
    CompareCommand command;
    command.scene = std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/cross/head_on_2d.toml";
    command.methods = {"md", "cd", "ed"};
    command.directory = dir;
    command.reference = "ed";
    command.plots = false;
    command.quiet = true;
    std::ostringstream out;
    REQUIRE(compare_command(command, out) == 0);
    for (const char* m : {"md", "cd", "ed"}) {
        const RunMeasures r = measure_run(dir / (std::string("head_on_2d-") + m + ".h5"));
        CHECK(r.status == "completed");
        REQUIRE(r.velocities.size() == 2);
        // The rigid answer ∓e v = ∓0.5 for every method (md to its O(Δt²) error).
        CHECK(r.velocities[0][0] == Approx(-0.5).epsilon(1e-3));
        CHECK(r.velocities[1][0] == Approx(0.5).epsilon(1e-3));
        CHECK(std::abs(r.momentum[0]) < 1e-12);
    }
    const std::string md = read_text(dir / "report.md");
    CHECK(md.find("## Differences to ed") != std::string::npos);
    CHECK(md.find("velocity of grain 1 (final)") != std::string::npos);
    CHECK(md.find("ζ") != std::string::npos);
    CHECK(read_text(dir / "report.html").find("<table>") != std::string::npos);

    // The incline: ed is listed with its reason, md and cd run.
    const std::filesystem::path incline = fresh_directory("incline");
    command.scene = std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/cross/incline_2d.toml";
    command.directory = incline;
    command.reference.clear();
    command.overrides = {"duration=0.2"};
    REQUIRE(compare_command(command, out) == 0);
    const std::string report = read_text(incline / "report.md");
    CHECK(report.find("| ed |") != std::string::npos);
    CHECK(report.find("cannot run: ed:") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(incline / "incline_2d-ed.h5"));
    std::filesystem::remove_all(dir.parent_path());
}
