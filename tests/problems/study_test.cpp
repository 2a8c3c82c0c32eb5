// `grains study`: the fits against their closed forms, the study file's checks, and a whole
// study of real runs (the free-flight method, cheap): its table, its fit, a failed point, and
// a second start that keeps what the first completed.
#include "core/errors.hpp"
#include "core/run_reader.hpp"
#include "problems/study/study_command.hpp"
#include "problems/study/study_fit.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <unistd.h>

using namespace grains;

namespace {

std::filesystem::path study_scratch(const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("grains_study_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

std::filesystem::path write_study(const std::string& name, const std::string& text) {
    const std::filesystem::path path = study_scratch(name);
    std::ofstream(path) << text;
    return path;
}

// The closed form of the straight-line fit with equal error bars σ: var(slope) = σ²/Sxx,
// var(intercept) = σ² Σx²/(n Sxx).
struct LineErrors {
    double intercept, slope;
};

LineErrors line_errors(const std::vector<FitPoint>& points, double sigma) {
    double mean = 0.0, sum2 = 0.0;
    for (const FitPoint& p : points) {
        mean += p.x;
        sum2 += p.x * p.x;
    }
    const double n = static_cast<double>(points.size());
    mean /= n;
    double sxx = 0.0;
    for (const FitPoint& p : points) {
        sxx += (p.x - mean) * (p.x - mean);
    }
    return {sigma * std::sqrt(sum2 / (n * sxx)), sigma / std::sqrt(sxx)};
}

// A study of the test's own, its runs by the grains program two at a time, without plots.
StudyCommand quiet_study(const std::string& name, const std::string& text) {
    StudyCommand command;
    command.study = write_study(name + ".study.toml", text);
    command.directory = study_scratch(name + "-study");
    command.program = GRAINS_CLI;
    command.jobs = 2;
    command.plots = false;
    command.quiet = true;
    return command;
}

} // namespace

TEST_CASE("study fits: a straight line through exact points, errors from the error bars",
          "[problems][study]") {
    std::vector<FitPoint> points;
    for (int k = 0; k < 8; ++k) {
        const double x = 0.01 * std::pow(1.8, k);
        points.push_back({x, 0.3 + 1.1 * x, 0.0, 0.01});
    }
    const FitResult r = fit_law(FitLaw::linear, points);
    REQUIRE(r.ok);
    CHECK(r.weighted);
    CHECK_FALSE(r.scaled); // χ² ≈ 0 < ν: the error bars are kept as they are
    CHECK(r.parameters[0] == Approx(0.3).margin(1e-12));
    CHECK(r.parameters[1] == Approx(1.1).epsilon(1e-12));
    const LineErrors e = line_errors(points, 0.01);
    CHECK(r.errors[0] == Approx(e.intercept).epsilon(1e-9));
    CHECK(r.errors[1] == Approx(e.slope).epsilon(1e-9));
}

TEST_CASE("study fits: scatter beyond the error bars scales the errors by Birge's ratio",
          "[problems][study]") {
    std::vector<FitPoint> points;
    for (int k = 0; k < 10; ++k) {
        const double x = 0.1 * k;
        // ±0.05 about the line, alternating, against error bars of 0.01: χ²/ν ≈ 25 · 10/8.
        points.push_back({x, 2.0 - 0.5 * x + (k % 2 == 0 ? 0.05 : -0.05), 0.0, 0.01});
    }
    const FitResult r = fit_law(FitLaw::linear, points);
    REQUIRE(r.ok);
    CHECK(r.scaled);
    const double birge = std::sqrt(r.chi2 / static_cast<double>(r.dof));
    CHECK(birge > 4.0);
    const LineErrors e = line_errors(points, 0.01);
    CHECK(r.errors[1] == Approx(e.slope * birge).epsilon(1e-9));
}

TEST_CASE("study fits: errors of x count through the slope (effective variance)",
          "[problems][study]") {
    std::vector<FitPoint> points;
    for (int k = 0; k < 6; ++k) {
        const double x = 1.0 + k;
        points.push_back({x, 3.0 * x - 1.0, 0.02, 0.04});
    }
    const FitResult r = fit_law(FitLaw::linear, points);
    REQUIRE(r.ok);
    CHECK(r.parameters[1] == Approx(3.0).epsilon(1e-12));
    // σ_eff² = σ_y² + (3 σ_x)² = 0.04² + 0.06².
    const LineErrors e = line_errors(points, std::hypot(0.04, 0.06));
    CHECK(r.errors[1] == Approx(e.slope).epsilon(1e-9));
    CHECK(r.errors[0] == Approx(e.intercept).epsilon(1e-9));
}

TEST_CASE("study fits: the arrest law and the flow rule recover their parameters",
          "[problems][study]") {
    // H_stop(θ) = B (θ_M − θ)/(θ − θ_m) with the seed's B = 1.2 d, θ_M = 35°, θ_m = 13.5°,
    // from the default start (no guess given).
    std::vector<FitPoint> arrest;
    for (double theta : {15.0, 17.0, 19.0, 22.0, 25.0, 28.0, 31.0}) {
        arrest.push_back({theta, 1.2 * (35.0 - theta) / (theta - 13.5), 0.0, 0.05});
    }
    const FitResult h = fit_law(FitLaw::arrest, arrest);
    REQUIRE(h.ok);
    CHECK(h.parameters[0] == Approx(1.2).epsilon(1e-7));
    CHECK(h.parameters[1] == Approx(35.0).epsilon(1e-7));
    CHECK(h.parameters[2] == Approx(13.5).epsilon(1e-7));
    std::vector<FitPoint> flow;
    for (double x : {1.0, 2.0, 4.0, 8.0}) {
        flow.push_back({x, 0.1 * x, 0.0, 0.0}); // no error bars: unweighted
    }
    const FitResult beta = fit_law(FitLaw::proportional, flow);
    REQUIRE(beta.ok);
    CHECK_FALSE(beta.weighted);
    CHECK(beta.parameters[0] == Approx(0.1).epsilon(1e-12));
    const FitResult few = fit_law(FitLaw::arrest, std::span(arrest).first(2));
    CHECK_FALSE(few.ok);
    CHECK(few.failure == "2 points for 3 parameters");
}

TEST_CASE("study file: its errors name the key and the problem", "[problems][study]") {
    const std::string scene =
        (std::filesystem::path(GRAINS_SOURCE_DIR) / "problems/scenes/two_grains.toml").string();
    const auto message = [&](const std::string& body) {
        const std::filesystem::path path =
            write_study("bad.toml", "scene = \"" + scene + "\"\n" + body);
        try {
            StudyCommand command;
            command.study = path;
            command.directory = study_scratch("bad-study");
            std::ostringstream out;
            study_command(command, out);
        } catch (const SceneError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK_THAT(message("methods = [\"mdd\"]\n[[point]]\n"),
               Catch::Contains("methods") && Catch::Contains("unknown method \"mdd\""));
    CHECK_THAT(message(""), Catch::Contains("at least one [[point]]"));
    CHECK_THAT(message("[[point]]\nname = \"a/b\"\n"), Catch::Contains("may hold only"));
    CHECK_THAT(message("[[point]]\nset = [\"duration\"]\n"),
               Catch::Contains("\"duration\" is not KEY=VALUE"));
    CHECK_THAT(message("[[point]]\nvalue = 1\n"), Catch::Contains("unknown key 'value'"));
    CHECK_THAT(message("[[point]]\n[[fit]]\nlaw = \"linear\"\nx = \"values.v\"\ny = "
                       "\"kinetic_energy\"\n"),
               Catch::Contains("has no value \"v\""));
    CHECK_THAT(message("series = [\"pressure\"]\n[[point]]\n[[fit]]\nlaw = \"linear\"\nx = "
                       "\"pressure\"\ny = \"kinetic_energy\"\n"),
               Catch::Contains("neither a measured series"));
    CHECK_THAT(message("[[point]]\n[[fit]]\nlaw = \"cubic\"\nx = \"a\"\ny = \"b\"\n"),
               Catch::Contains("law"));
    // A fit of a study measuring `pressure`, whose one point has the value v.
    const std::string fit_of_v =
        "series = [\"pressure\"]\n[[point]]\nvalues = { v = 1 }\n[[fit]]\n";
    CHECK_THAT(
        message(fit_of_v + "law = \"linear\"\nx = \"values.v\"\ny = \"pressure / values.w\"\n"),
        Catch::Contains("[[fit]] 1") && Catch::Contains("has no value \"w\""));
    CHECK_THAT(message(fit_of_v + "law = \"linear\"\nx = \"values.v\"\ny = \"pressure / 2\"\n"),
               Catch::Contains("the divisor of SERIES / values.NAME must be values.NAME"));
    CHECK_THAT(message(fit_of_v + "law = \"arrest\"\nx = \"pressure\"\ny = \"values.v\"\n"
                                  "arrest_series = \"pressure\"\narrest_below = 1\n"),
               Catch::Contains("an arrest fit's x and y are values.NAME"));
    CHECK_THAT(message(fit_of_v + "law = \"arrest\"\nx = \"values.v\"\ny = \"values.v\"\n"
                                  "parameters = [\"B\", \"M\", \"m\"]\nhold = { theta_M = 35 }\n"),
               Catch::Contains("\"theta_M\" is not one of the fit's parameters"));
    CHECK_THAT(message("[[point]]\n[[fit]]\nlaw = \"linear\"\nx = \"a\"\ny = \"b\"\n"
                       "arrest_below = 1\n"),
               Catch::Contains("needs arrest_series"));
}

TEST_CASE("study: free flights over three speeds, their kinetic energy fitted, then resumed",
          "[problems][study]") {
    // Two disks of mass π/4 in free flight, grain 0 at speed v and grain 1 at 1: the kinetic
    // energy is π/8 (v² + 1) at every instant, so the straight-line fit against v² has both
    // parameters π/8, exactly; the constant series has no spread, so the fit is unweighted.
    const std::string scene =
        (std::filesystem::path(GRAINS_SOURCE_DIR) / "problems/scenes/two_grains.toml").string();
    std::string text = "scene = \"" + scene +
                       "\"\nmethods = [\"free\"]\nseries = [\"kinetic_energy\", \"momentum_x\"]\n";
    for (int v = 1; v <= 3; ++v) {
        text += "[[point]]\nname = \"v" + std::to_string(v) + "\"\nset = [\"grain.0.velocity=[" +
                std::to_string(v) + ",0]\"]\nvalues = { v2 = " + std::to_string(v * v) + " }\n";
    }
    text += "[[point]]\nname = \"bad\"\nset = [\"grain.0.diameter=-1\"]\nvalues = { v2 = 0 }\n";
    text += "[[fit]]\nlaw = \"linear\"\nx = \"values.v2\"\ny = \"kinetic_energy\"\n"
            "parameters = [\"K1\", \"half_m\"]\n";
    StudyCommand command = quiet_study("free", text);
    std::ostringstream out;
    CHECK(study_command(command, out) == 2); // the bad point fails, the others complete
    CHECK_THAT(out.str(), Catch::Contains("3 run, 0 kept, 1 failed"));
    const std::string table = test::read_text(command.directory / "table.csv");
    CHECK_THAT(table, Catch::Contains("v2,free,completed,1,"));
    CHECK_THAT(table, Catch::Contains("bad,free,failed"));
    const std::string fits = test::read_text(command.directory / "fits.csv");
    std::istringstream lines(fits);
    std::string header, k1, half_m;
    std::getline(lines, header);
    std::getline(lines, k1);
    std::getline(lines, half_m);
    const auto value = [](const std::string& row) {
        // fit,method,law,x,y,ok,parameter,value,…
        std::istringstream s(row);
        std::string field;
        for (int k = 0; k < 8; ++k) {
            std::getline(s, field, ',');
        }
        return std::stod(field);
    };
    CHECK(value(k1) == Approx(std::numbers::pi / 8).epsilon(1e-12));
    CHECK(value(half_m) == Approx(std::numbers::pi / 8).epsilon(1e-12));
    CHECK_THAT(test::read_text(command.directory / "study.md"),
               Catch::Contains("bad-free: exit 1") && Catch::Contains("diameter"));

    // Started again: the completed runs are kept, only the failed one runs again.
    std::ostringstream again;
    CHECK(study_command(command, again) == 2);
    CHECK_THAT(again.str(), Catch::Contains("0 run, 3 kept, 1 failed"));
}

TEST_CASE("study: a chain continues each point from the previous one's last frame",
          "[problems][study]") {
    // 16 frictional disks in a sheared periodic cell, γ̇ = 0.5 then 0.25 (diameters 0.80 … 0.95,
    // apart at t = 0): the second run starts where the first ended (its `from`), runs the scene's
    // duration after it, and shears at its own rate.
    std::ostringstream scene;
    scene << "dimension = 2\nduration = 0.2\noutput_interval = 0.02\n[law]\nkn = 1e4\nfriction = "
             "0.5\nrestitution = 0.5\n[cell]\nlower = [0, 0]\nupper = [4, 4]\nshear_rate = "
             "0.5\ninitial_mean_flow = true\n";
    for (int k = 0; k < 16; ++k) {
        scene << "[[grain]]\nposition = [" << 0.5 + k % 4 << ", " << 0.5 + k / 4
              << "]\ndiameter = " << 0.8 + 0.01 * k << "\ndensity = 1\n";
    }
    const std::filesystem::path scene_file = write_study("chain_scene.toml", scene.str());
    StudyCommand command;
    command.study = write_study("chain.study.toml",
                                "scene = \"chain_scene.toml\"\nmethods = [\"md\"]\nchain = true\n"
                                "series = [\"shear_rate\"]\n[[point]]\nname = \"fast\"\nset = "
                                "[\"cell.shear_rate=0.5\"]\n[[point]]\nname = \"slow\"\nset = "
                                "[\"cell.shear_rate=0.25\"]\n");
    command.directory = study_scratch("chain-study");
    command.program = GRAINS_CLI;
    command.plots = false;
    command.quiet = true;
    std::ostringstream out;
    REQUIRE(study_command(command, out) == 0);
    const RunReader fast(command.directory / "runs" / "fast-md.h5");
    const RunReader slow(command.directory / "runs" / "slow-md.h5");
    CHECK(slow.from() == std::filesystem::absolute(command.directory / "runs" / "fast-md.h5"));
    CHECK(fast.frame_time(fast.frame_count() - 1) == Approx(0.2));
    CHECK(slow.frame_time(0) == Approx(0.22));
    CHECK(slow.frame_time(slow.frame_count() - 1) == Approx(0.4));
    const std::vector<double> shear = slow.read_series("cell_shear_displacement");
    const std::vector<double> before = fast.read_series("cell_shear_displacement");
    CHECK(shear.back() == Approx(before.back() + 0.25 * 4.0 * 0.2).epsilon(1e-9));
}

TEST_CASE("study fits: arrest thresholds bracket each thickness between arrested and flowing runs",
          "[problems][study]") {
    // H = 4: arrested at 15° and 16°, flowing from 17°: θ_stop = 16.5 ± 1/√12. H = 8: a run at
    // 14° flows below one arrested at 15° (the bracket reversed, noted), the point over it.
    // H = 12: every run arrested, no point.
    const std::vector<ArrestRun> runs{{15.0, 4.0, true},  {17.0, 4.0, false}, {16.0, 4.0, true},
                                      {18.0, 4.0, false}, {14.0, 8.0, false}, {15.0, 8.0, true},
                                      {13.0, 12.0, true}, {14.0, 12.0, true}};
    const ArrestThresholds t = arrest_thresholds(runs);
    REQUIRE(t.points.size() == 2);
    CHECK(t.points[0].x == 16.5);
    CHECK(t.points[0].y == 4.0);
    CHECK(t.points[0].sx == Approx(1.0 / std::sqrt(12.0)).epsilon(1e-15));
    CHECK(t.points[0].sy == 0.0);
    CHECK(t.points[1].x == 14.5);
    REQUIRE(t.notes.size() == 2);
    CHECK_THAT(t.notes[0], Catch::Contains("y = 8: a run flowed at x = 14 below one arrested"));
    CHECK_THAT(t.notes[1], Catch::Contains("y = 12: every run arrested"));
}

TEST_CASE("study fits: arrest thresholds with errors in θ only are fitted in θ",
          "[problems][study]") {
    // Thresholds θ_stop(H) on the seed's law with an error in θ only: the fit is weighted, by
    // the residuals in θ of the inverse law θ = (B θ_M + θ_m H)/(H + B). Exact points give the
    // law back; scattered ones are scaled by Birge's ratio; and thick layers arrested at one
    // angle (a plateau at θ_m, where H(θ) is vertical and its linearised weights vanish) still
    // fit, with θ_m just below the plateau.
    std::vector<FitPoint> exact, scattered;
    int k = 0;
    for (double h : {2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0}) {
        const double theta = (1.2 * 35.0 + 13.5 * h) / (h + 1.2);
        exact.push_back({theta, h, 0.3, 0.0});
        scattered.push_back({theta + (k++ % 2 == 0 ? 0.4 : -0.4), h, 0.1, 0.0});
    }
    const FitResult fit = fit_law(FitLaw::arrest, exact);
    REQUIRE(fit.ok);
    CHECK(fit.weighted);
    CHECK(fit.parameters[0] == Approx(1.2).epsilon(1e-8));
    CHECK(fit.parameters[1] == Approx(35.0).epsilon(1e-8));
    CHECK(fit.parameters[2] == Approx(13.5).epsilon(1e-8));
    const FitResult noisy = fit_law(FitLaw::arrest, scattered);
    REQUIRE(noisy.ok);
    CHECK(noisy.scaled); // ±0.4 about the law with error bars of 0.1: χ²/ν ≫ 1
    CHECK(std::abs(noisy.parameters[2] - 13.5) < 3.0 * noisy.errors[2]);
    const std::vector<FitPoint> plateau{{18.75, 2.0, 0.15, 0.0},
                                        {17.75, 4.0, 0.15, 0.0},
                                        {15.75, 6.0, 0.15, 0.0},
                                        {15.75, 8.0, 0.15, 0.0},
                                        {15.75, 12.0, 0.15, 0.0}};
    const FitResult flat = fit_law(FitLaw::arrest, plateau);
    REQUIRE(flat.ok);
    CHECK(flat.parameters[2] < 15.75);
    CHECK(flat.parameters[2] > 14.0);
}

TEST_CASE("study: an arrest fit of free flights, its criterion a series over a point's value",
          "[problems][study]") {
    // Grain 0 at speed v, grain 1 at rest: kinetic energy π v²/8. Arrested when that over
    // values.scale = 2 is below 0.25: v = 0 and 1 (π/16 = 0.196) arrested, v = 2 (π/4) flowing,
    // so the threshold of H = 1 is v = 1.5 ± 1/√12; H = 2 has flowing runs only. One threshold
    // cannot fix the arrest law's three parameters: the fit says so.
    const std::string scene =
        (std::filesystem::path(GRAINS_SOURCE_DIR) / "problems/scenes/two_grains.toml").string();
    std::string text = "scene = \"" + scene +
                       "\"\nmethods = [\"free\"]\nseries = [\"kinetic_energy\"]\n"
                       "set = [\"grain.1.velocity=[0,0]\", \"duration=0.05\"]\n";
    for (const auto& [v, h] : std::vector<std::pair<int, int>>{{0, 1}, {1, 1}, {2, 1}, {2, 2}}) {
        text += "[[point]]\nname = \"v" + std::to_string(v) + "H" + std::to_string(h) +
                "\"\nset = [\"grain.0.velocity=[" + std::to_string(v) +
                ",0]\"]\nvalues = { v = " + std::to_string(v) + ", H = " + std::to_string(h) +
                ", scale = 2 }\n";
    }
    text += "[[fit]]\nlaw = \"arrest\"\nx = \"values.v\"\ny = \"values.H\"\n"
            "arrest_series = \"kinetic_energy / values.scale\"\narrest_below = 0.25\n";
    StudyCommand command = quiet_study("arrest", text);
    std::ostringstream out;
    REQUIRE(study_command(command, out) == 0);
    const std::string points = test::read_text(command.directory / "fit-1-points.csv");
    std::istringstream lines(points);
    std::string header, fitted;
    std::getline(lines, header);
    std::getline(lines, fitted);
    CHECK(header == "method,role,x,sx,y,sy");
    CHECK_THAT(fitted, Catch::StartsWith("free,fitted,1.5,0.288675134594812"));
    CHECK_THAT(points, Catch::Contains("free,arrested,1,0,1,0") &&
                           Catch::Contains("free,flowing,2,0,1,0") &&
                           Catch::Contains("free,flowing,2,0,2,0"));
    const std::string report = test::read_text(command.directory / "study.md");
    CHECK_THAT(report, Catch::Contains("1 points for 3 parameters") &&
                           Catch::Contains("y = 2: every run flowed"));
}

TEST_CASE("study fits: a held parameter stays at its value and leaves the others to the points",
          "[problems][study]") {
    // Thresholds on the law with θ_M = 35: holding θ_M at 35 recovers B and θ_m exactly, with ν
    // counting two parameters; holding it at 30 moves B and θ_m and leaves a residual.
    std::vector<FitPoint> points;
    for (double h : {2.0, 3.0, 4.0, 6.0, 8.0, 12.0}) {
        points.push_back({(1.2 * 35.0 + 13.5 * h) / (h + 1.2), h, 0.2, 0.0});
    }
    const std::vector<std::optional<double>> at35{std::nullopt, 35.0, std::nullopt};
    const FitResult fit = fit_law(FitLaw::arrest, points, {}, at35);
    REQUIRE(fit.ok);
    CHECK(fit.dof == 4);
    CHECK(fit.parameters[1] == 35.0);
    CHECK(fit.errors[1] == 0.0);
    CHECK(fit.parameters[0] == Approx(1.2).epsilon(1e-8));
    CHECK(fit.parameters[2] == Approx(13.5).epsilon(1e-8));
    const std::vector<std::optional<double>> at30{std::nullopt, 30.0, std::nullopt};
    const FitResult off = fit_law(FitLaw::arrest, points, {}, at30);
    REQUIRE(off.ok);
    CHECK(off.parameters[1] == 30.0);
    CHECK(off.chi2 > 1e-6);
    CHECK(off.errors[0] > 0.0);
}
