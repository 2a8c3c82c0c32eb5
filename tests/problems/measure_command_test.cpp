// `grains measure` on real run files: steady starts, means with error bars, --from, --csv, and
// the errors for a series the file lacks or a file that is not a run file.
#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "core/scene_reader.hpp"
#include "problems/cli/measure_command.hpp"
#include "solvers/registry.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <unistd.h>

using namespace grains;

namespace {

std::filesystem::path measure_scratch(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_measure_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

// Two grains in free flight under gravity, 200 frames: the momentum along x is constant (steady
// from t = 0, no spread but round-off), the kinetic energy grows as t² to the end (never
// steady).
std::filesystem::path free_fall_run() {
    const AnyScene any = read_scene_text(R"(dimension = 2
duration = 2.0
output_interval = 0.01
gravity = [0, -1]
[[grain]]
position = [0, 0]
velocity = [1, 0]
diameter = 1
density = 1
[[grain]]
position = [5, 0]
velocity = [0.5, 0]
diameter = 1
density = 1
)",
                                         "fall.toml");
    const Scene<2>& scene = std::get<Scene<2>>(any);
    std::unique_ptr<Method<2>> free = make_method<2>("free", scene);
    RunOptions options;
    options.output = measure_scratch("fall.h5");
    run<2>(scene, *free, options);
    return options.output;
}

} // namespace

TEST_CASE("measure: a constant series is steady from the start, a growing one never",
          "[problems][measure]") {
    MeasureCommand command;
    command.run = free_fall_run();
    command.series = {"momentum_x", "kinetic_energy"};
    command.csv = measure_scratch("fall.csv");
    std::ostringstream out;
    REQUIRE(measure_command(command, out) == 0);
    const std::string text = out.str();
    INFO(text);
    // p_x = Σ m v_x = (π/4)(1 + 0.5) at every instant: steady from 0, an error of round-off.
    CHECK(text.find("momentum_x            steady from 0 (MSER-5); 1.1781 ± ") !=
          std::string::npos);
    CHECK(text.find("kinetic_energy        not steady (MSER-5)") != std::string::npos);
    const std::string csv = read_text(command.csv);
    CHECK(csv.rfind("series,steady_from,steady,used_from,mean,standard_error,", 0) == 0);
    const std::size_t row = csv.find("\nmomentum_x,0,1,");
    REQUIRE(row != std::string::npos);
    std::istringstream fields(csv.substr(row + 1));
    std::string name, steady_from, steady, used_from, mean, error;
    std::getline(fields, name, ',');
    std::getline(fields, steady_from, ',');
    std::getline(fields, steady, ',');
    std::getline(fields, used_from, ',');
    std::getline(fields, mean, ',');
    std::getline(fields, error, ',');
    CHECK(std::stod(mean) == Approx(0.375 * M_PI).epsilon(1e-14));
    CHECK(std::stod(error) < 1e-14);
    CHECK(csv.find("\nkinetic_energy,") != std::string::npos);
}

TEST_CASE("measure: --from sets the start of every average", "[problems][measure]") {
    MeasureCommand command;
    command.run = free_fall_run();
    command.series = {"momentum_y"};
    command.from = 1.5;
    std::ostringstream out;
    measure_command(command, out);
    // 51 rows from t = 1.5: the last 32 of them, from t = 1.69.
    CHECK(out.str().find("momentum_y            from 1.5; ") != std::string::npos);
    CHECK(out.str().find("over t ≥ 1.69 (32 samples)") != std::string::npos);
}

TEST_CASE("measure: a series without a value at any instant says so", "[problems][measure]") {
    // Two grains flying apart never touch: no force-bearing contact, so no fabric, and no
    // friction, so no mobilisation; their solid fraction (over the extent of the two) has one.
    MeasureCommand command;
    command.run = free_fall_run();
    command.series = {"mobilisation", "fabric_xx", "solid_fraction"};
    std::ostringstream out;
    measure_command(command, out);
    CHECK(out.str().find("mobilisation          no value at any instant") != std::string::npos);
    CHECK(out.str().find("fabric_xx             no value at any instant") != std::string::npos);
    CHECK(out.str().find("solid_fraction        no value") == std::string::npos);
    CHECK(out.str().find("solid_fraction") != std::string::npos);
}

TEST_CASE("measure: a missing series and a file that is not a run are bad input",
          "[problems][measure]") {
    MeasureCommand command;
    command.run = free_fall_run();
    command.series = {"no_such_series"};
    std::ostringstream out;
    CHECK_THROWS_AS(measure_command(command, out), SceneError);
    const std::filesystem::path text = measure_scratch("not_a_run.h5");
    std::ofstream(text) << "not HDF5\n";
    command.run = text;
    command.series = {};
    CHECK_THROWS_WITH(measure_command(command, out), Catch::Contains("not a grains run file"));
}
