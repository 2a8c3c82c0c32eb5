// A run continued from a frame of another (`from`, core/continuation.hpp) is the uninterrupted
// run, bit for bit: md with friction (its tangential springs), in a sheared Lees–Edwards cell and
// between walls under gravity, and cd (its warm start: the solver's iteration counts), with 1 and
// 2 threads; and every bad `from` is a SceneError that names what is wrong.
#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "solvers/registry.hpp"
#include "tests/support/raised_wall.hpp"
#include "tests/support/same_bits.hpp"
#include "tests/support/walled_pack.hpp"

#include <catch2/catch.hpp>

#include <hdf5.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace grains;

namespace {

std::filesystem::path restart_dir() {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("grains_restart_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

// 6 × 6 grains of diameters d … d + 0.05 on a square lattice of spacing 1 (slightly overlapping
// for d = 1, so that contacts press and slide from the first step), with small velocities.
std::string restart_grains(double y0, double d) {
    std::ostringstream s;
    s.precision(17);
    for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) {
            const int k = 6 * a + b;
            s << "[[grain]]\nposition = [" << 0.5 + b << ", " << y0 + a << "]\nvelocity = ["
              << 0.1 * std::sin(1.7 * k) << ", " << 0.1 * std::cos(2.3 * k)
              << "]\ndiameter = " << d + 0.01 * (k % 6) << "\ndensity = 1\n";
        }
    }
    return s.str();
}

// md in a Lees–Edwards cell sheared at γ̇ = 0.5, frictional.
// The frictional law of the sheared cells, pressed grains accepted.
const std::string restart_cell_law = R"([law]
kn = 1e4
friction = 0.5
restitution = 0.5
[md]
allow_initial_overlap = true
)";

std::string md_cell_scene() {
    return "dimension = 2\nduration = 0.4\noutput_interval = 0.04\n" + restart_cell_law + R"([cell]
lower = [0, 0]
upper = [6, 6]
shear_rate = 0.5
initial_mean_flow = true
)" + restart_grains(0.5, 1.0);
}

// cd in a Lees–Edwards cell sheared at γ̇ = 0.5 with σ_yy → 5, compressed by it into contact:
// the stress axis follows the filtered stress (τ = 50 Δt = 0.1, about an output interval),
// part of cd's history.
std::string cd_cell_scene() {
    return "dimension = 2\nduration = 1.2\noutput_interval = 0.12\n" + restart_cell_law + R"([cd]
timestep = 2e-3
tolerance = 1e-6
max_iterations = 300
[cell]
lower = [0, 0]
upper = [6, 6]
control = ["strain_rate", "stress"]
stress = [0, 5]
stress_viscosity = 1
max_strain_rate = 1
shear_rate = 0.5
initial_mean_flow = true
)" + restart_grains(0.5, 0.95);
}

// Grains under gravity between a floor and a servo-controlled lid, periodic along x: pressed
// (diameter 1) for md, falling into contact (0.95) for cd, whose solver converges slowly on a
// pressed square lattice.
std::string walls_scene(double diameter = 1.0) {
    return test::walled_pack(6, 8, 6.4) + restart_grains(0.5, diameter);
}

// The pack of walls_scene() under a massive rough lid (a rigid body of 6 glued grains, pressed
// down and dragged along x) instead of the servo wall.
std::string body_scene(double diameter) {
    std::string s = walls_scene(diameter);
    const std::size_t lid = s.find("[[wall]]\npoint = [0, 6.4]");
    s.erase(lid, s.find("[[grain]]") - lid);
    s.insert(s.find("[[grain]]"), "[[body]]\ncontrol = [\"velocity\", \"force\"]\nvelocity = [0.5, "
                                  "0]\nforce = [0, -5]\nmass = 5\n");
    std::ostringstream grains;
    for (int b = 0; b < 6; ++b) {
        grains << "[[grain]]\nposition = [" << 0.5 + b << ", 6.55]\ndiameter = 1\ndensity = 1\n"
               << "body = 0\n";
    }
    return s + grains.str();
}

template <int D = 2>
Scene<D> scene_from_text(const std::string& text, const std::filesystem::path& file) {
    return std::get<Scene<D>>(read_scene_text(text, file.string()));
}

template <int D>
RunSummary run_to(const Scene<D>& scene, const std::string& method,
                  const std::filesystem::path& output) {
    std::unique_ptr<Method<D>> m = make_method<D>(method, scene);
    RunOptions options;
    options.output = output;
    const RunResult<D> result = run<D>(scene, *m, options);
    REQUIRE_FALSE(result.summary.failed);
    return result.summary;
}

using test::same_bits;
using test::same_state;

// Runs `text` 0 → T, then again from frame K of that run, and compares the continued run's
// frames and series rows with the uninterrupted run's from frame K + 1 on, bit for bit.
template <int D = 2>
void check_continuation(const std::string& text, const std::string& method, std::size_t K,
                        int threads, const std::string& name) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    const std::filesystem::path dir = restart_dir();
    const std::filesystem::path full = dir / (name + "_full.h5");
    const std::filesystem::path cont = dir / (name + "_cont.h5");
    run_to(scene_from_text<D>(text, dir / (name + ".toml")), method, full);
    // Top-level keys go before the tables (after them they would belong to the last table); the
    // path is relative to the scene file's directory.
    const std::string continued = "from = \"" + full.filename().string() +
                                  "\"\nfrom_frame = " + std::to_string(K) + "\n" + text;
    run_to(scene_from_text<D>(continued, dir / (name + "_cont.toml")), method, cont);
    omp_set_num_threads(saved);

    const RunReader a(full), b(cont);
    REQUIRE(b.from() == full.string());
    REQUIRE(a.frame_count() == 11);
    REQUIRE(b.frame_count() == a.frame_count() - K - 1);
    for (std::size_t f = 0; f < b.frame_count(); ++f) {
        INFO(name << ": frame " << f << " of the continued run");
        const State<D> x = a.read_state<D>(f + K + 1), y = b.read_state<D>(f);
        CHECK(same_state(x, y));
        CHECK(same_bits(x.body_displacement, y.body_displacement));
        CHECK(same_bits(x.body_velocity, y.body_velocity));
        const FrameContacts<D> p = a.read_contacts<D>(f + K + 1), q = b.read_contacts<D>(f);
        CHECK(same_bits(p.i, q.i));
        CHECK(same_bits(p.force, q.force));
    }
    // The frames continued hold pressed contacts (springs, percussions): the history mattered.
    std::size_t touching = 0;
    for (std::size_t f = 0; f < b.frame_count(); ++f) {
        touching += b.read_contacts<D>(f).size();
    }
    CHECK(touching > 10 * b.frame_count());
    REQUIRE(b.series_length() == b.frame_count());
    for (const std::string& series : a.series_names()) {
        INFO(name << ": series " << series);
        std::vector<double> x = a.read_series(series);
        x.erase(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(K + 1));
        CHECK(same_bits(x, b.read_series(series)));
    }
}

} // namespace

TEST_CASE("md continued from a frame of a sheared Lees–Edwards cell is the uninterrupted run",
          "[solvers][restart]") {
    const std::string text = md_cell_scene();
    for (const int threads : {1, 2}) {
        check_continuation(text, "md", 4, threads, "md_cell_" + std::to_string(threads));
    }
}

TEST_CASE("md continued from a frame of a sheared 3D cell of spinning spheres is the "
          "uninterrupted run",
          "[solvers][restart]") {
    // 27 spheres of diameters 1.00 … 1.08 on a cubic lattice of spacing 1 in a cell of side 3.
    std::ostringstream s;
    s << "dimension = 3\nduration = 0.2\noutput_interval = 0.02\n"
      << restart_cell_law << R"([cell]
lower = [0, 0, 0]
upper = [3, 3, 3]
shear_rate = 1
initial_mean_flow = true
)";
    for (int k = 0; k < 27; ++k) {
        s << "[[grain]]\nposition = [" << 0.5 + k % 3 << ", " << 0.5 + (k / 3) % 3 << ", "
          << 0.5 + k / 9 << "]\nangular_velocity = [" << 0.1 * (k % 5)
          << ", 0, 0.2]\ndiameter = " << 1.0 + 0.01 * (k % 9) << "\ndensity = 1\n";
    }
    check_continuation<3>(s.str(), "md", 4, 1, "md_cell_3d");
}

TEST_CASE("md continued between walls under gravity is the uninterrupted run",
          "[solvers][restart]") {
    for (const int threads : {1, 2}) {
        check_continuation(walls_scene(1.0), "md", 3, threads,
                           "md_walls_" + std::to_string(threads));
    }
}

TEST_CASE("cd continued from a frame of a sheared cell at constant normal stress is the "
          "uninterrupted run",
          "[solvers][restart]") {
    const std::string text = cd_cell_scene();
    for (const int threads : {1, 2}) {
        check_continuation(text, "cd", 4, threads, "cd_cell_" + std::to_string(threads));
    }
}

TEST_CASE("cd continued between walls under gravity is the uninterrupted run",
          "[solvers][restart]") {
    for (const int threads : {1, 2}) {
        check_continuation(walls_scene(0.95), "cd", 3, threads,
                           "cd_walls_" + std::to_string(threads));
    }
}

TEST_CASE("md and cd continued under a massive rigid lid are the uninterrupted runs",
          "[solvers][restart]") {
    for (const std::string method : {"md", "cd"}) {
        check_continuation(body_scene(method == "md" ? 1.0 : 0.95), method, 6, 1, method + "_body");
    }
}

namespace {

// A profile dataset of a run file, flattened, and its row count.
std::vector<double> restart_profile(const std::filesystem::path& file, const std::string& name,
                                    hsize_t& rows) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t d = H5Dopen2(f, ("/profiles/" + name).c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t space = H5Dget_space(d);
    std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    std::size_t count = 1;
    for (const hsize_t s : dims) {
        count *= static_cast<std::size_t>(s);
    }
    std::vector<double> out(count);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
    rows = dims[0];
    return out;
}

} // namespace

TEST_CASE("md continued with profiles averaged over the interval is the uninterrupted run",
          "[solvers][restart]") {
    // Samples every 3 steps of the 20 of an interval: the continued run samples the same steps
    // from the frame on, its first interval's mean starting empty as the uninterrupted one's.
    const std::string text =
        walls_scene(1.0) + "[measure]\nlayer_thickness = 1\nprofile_every = 3\n";
    for (const int threads : {1, 2}) {
        const std::string name = "md_profiles_" + std::to_string(threads);
        check_continuation(text, "md", 3, threads, name);
        const std::filesystem::path dir = restart_dir();
        for (const char* profile : {"solid_fraction", "velocity", "velocity_fluctuation", "stress",
                                    "inertial_number", "lower", "upper"}) {
            INFO(name << ": profile " << profile);
            hsize_t full_rows = 0, cont_rows = 0;
            std::vector<double> a = restart_profile(dir / (name + "_full.h5"), profile, full_rows);
            const std::vector<double> b =
                restart_profile(dir / (name + "_cont.h5"), profile, cont_rows);
            REQUIRE(full_rows == cont_rows + 4);
            a.erase(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(a.size() / full_rows * 4));
            CHECK(same_bits(a, b));
        }
    }
}

namespace {

// The SceneError message of running `text` (a scene file in the restart directory) with
// `method`, or "" when it runs.
std::string continuation_error(const std::string& text, const std::string& method,
                               const std::filesystem::path& output = {}) {
    const std::filesystem::path dir = restart_dir();
    try {
        const AnyScene any = read_scene_text(text, (dir / "bad.toml").string());
        if (std::holds_alternative<Scene<3>>(any)) {
            run_to<3>(std::get<Scene<3>>(any), method, output);
        } else {
            run_to<2>(std::get<Scene<2>>(any), method, output);
        }
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST_CASE("a bad `from` is a SceneError naming the file, the frame and what differs",
          "[solvers][restart]") {
    const std::filesystem::path dir = restart_dir();
    const std::filesystem::path source = dir / "source.h5";
    const std::string text = walls_scene();
    run_to(scene_from_text(text, dir / "source.toml"), "md", source);
    const auto from = [&](const std::string& file, const std::string& more = "") {
        return "from = \"" + file + "\"\n" + more + text;
    };
    using Catch::Matchers::Contains;

    CHECK_THAT(continuation_error(from("missing.h5"), "md"), Contains("does not exist"));
    CHECK_THAT(continuation_error(from("missing.h5"), "md"), Contains("missing.h5"));
    {
        std::ofstream(dir / "not_a_run.h5") << "not HDF5\n";
        CHECK_THAT(continuation_error(from("not_a_run.h5"), "md"), Contains("not an HDF5 file"));
    }
    CHECK_THAT(continuation_error(from("source.h5", "from_frame = 11\n"), "md"),
               Contains("from_frame = 11 is out of range: the file holds frames 0 to 10"));
    // The last frame (the default) is at the duration: nothing is left to run.
    CHECK_THAT(continuation_error(from("source.h5"), "md"),
               Contains("frame 10: the frame's time 0.2 is not before duration"));
    CHECK_THAT(continuation_error(from("source.h5", "from_frame = 2\n"), "cd"),
               Contains("the history is md's, this run is cd's"));
    CHECK_THAT(continuation_error(from("source.h5", "from_frame = 2\n"), "free"),
               Contains("the history is md's, this run is free's"));
    {
        // A grain fewer: the counts named.
        std::string fewer = from("source.h5", "from_frame = 2\n");
        fewer.erase(fewer.rfind("[[grain]]"));
        CHECK_THAT(continuation_error(fewer, "md"),
                   Contains("frame 2: the file has 36 grains, the scene 35"));
    }
    {
        CHECK_THAT(continuation_error("from = \"source.h5\"\ndimension = 3\nduration = 1\n"
                                      "[[grain]]\nposition = [0, 0, 0]\ndiameter = 1\n"
                                      "density = 1\n",
                                      "free"),
                   Contains("the file holds a 2D run, the scene is 3D"));
    }
    CHECK_THAT(continuation_error(from("source.h5", "from_frame = 2\n"), "md", source),
               Contains("the output is the file being continued"));
    CHECK_THAT(continuation_error("from_frame = 2\n" + text, "md"),
               Contains("from_frame = 2: needs `from`"));
}

TEST_CASE("a continued run's file records its origin; --set from overrides a string",
          "[solvers][restart]") {
    const std::filesystem::path dir = restart_dir();
    const std::filesystem::path source = dir / "origin_source.h5";
    const std::string text = walls_scene();
    run_to(scene_from_text(text, dir / "origin.toml"), "md", source);
    const std::vector<std::string> overrides = {"from=origin_source.h5", "from_frame=7"};
    const Scene<2> scene =
        std::get<Scene<2>>(read_scene_text(text, (dir / "origin.toml").string(), overrides));
    REQUIRE(scene.from == (dir / "origin_source.h5").string());
    const std::filesystem::path output = dir / "origin_continued.h5";
    run_to(scene, "md", output);
    const RunReader reader(output);
    CHECK(reader.from() == source.string());
    CHECK(reader.frame_count() == 3);
    CHECK(reader.frame_time(0) == output_instant(8, 0.2, 0.02));
}

TEST_CASE("cd's warm start is in its history: without its percussions the solver takes other "
          "iterations",
          "[solvers][restart]") {
    // One thread: the case is about the history, not threads (cd's parallel components only
    // cost time at this size).
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const std::filesystem::path dir = restart_dir();
    const std::filesystem::path full = dir / "warm_full.h5";
    const Scene<2> scene = scene_from_text(walls_scene(0.95), dir / "warm.toml");
    run_to(scene, "cd", full);
    const RunReader reader(full);
    const std::size_t K = 5;
    const std::vector<double> iterations = reader.read_series("solver_iterations");
    const std::vector<double> x_next = [&] {
        std::vector<double> x;
        for (const Vec<2>& p : reader.read_state<2>(K + 1).position) {
            x.push_back(p[0]);
        }
        return x;
    }();
    // One output interval from frame K through the method's own interface, as a run loop (or a
    // later stage of a scene) would: with the stored history, and with its percussions zeroed.
    const auto interval = [&](bool warm) {
        State<2> state = reader.read_state<2>(K);
        MethodHistory history = reader.read_history(K);
        if (!warm) {
            for (HistoryArray& a : history.arrays) {
                if (a.name == "percussion") {
                    std::fill(a.values.begin(), a.values.end(), 0.0);
                }
            }
        }
        std::unique_ptr<Method<2>> m = make_method<2>("cd", scene);
        m->restore(state, history);
        m->advance(state, output_instant(K + 1, scene.duration, scene.output_interval));
        const std::vector<std::string> names = m->series_names();
        std::vector<double> own(names.size());
        m->series_values(own);
        const auto k = static_cast<std::size_t>(
            std::find(names.begin(), names.end(), "solver_iterations") - names.begin());
        REQUIRE(k < names.size());
        std::vector<double> x;
        for (const Vec<2>& p : state.position) {
            x.push_back(p[0]);
        }
        return std::make_pair(own[k], x);
    };
    const auto [warm_iterations, warm_x] = interval(true);
    CHECK(warm_iterations == iterations[K + 1]);
    CHECK(same_bits(warm_x, x_next));
    const auto [cold_iterations, cold_x] = interval(false);
    CHECK(cold_iterations != iterations[K + 1]);
    CHECK_FALSE(same_bits(cold_x, x_next));
    omp_set_num_threads(saved);
}

TEST_CASE("a run continued with another drive continues the boundary from where it was",
          "[solvers][restart]") {
    // The lid of body_scene is dragged at 0.5 along x, the cell of md_cell_scene sheared at
    // 0.5; the continued scenes drag at 0.2 and shear at 0.25. The lid goes on from its
    // displacement at the frame (no jump back to 0.2 t) at the new speed, exactly on its
    // imposed axis; the cell's shear displacement grows at the new rate.
    const std::filesystem::path dir = restart_dir();
    for (const std::string method : {"md", "cd"}) {
        INFO(method);
        const std::string text = body_scene(method == "md" ? 1.0 : 0.95);
        const std::filesystem::path full = dir / ("drive_" + method + ".h5");
        run_to(scene_from_text(text, dir / "drive.toml"), method, full);
        std::string slower = text;
        slower.replace(slower.find("velocity = [0.5, 0]"), 19, "velocity = [0.2, 0]");
        const std::filesystem::path cont = dir / ("drive_" + method + "_cont.h5");
        run_to(scene_from_text("from = \"" + full.filename().string() + "\"\nfrom_frame = 4\n" +
                                   slower,
                               dir / "drive_cont.toml"),
               method, cont);
        const RunReader a(full), b(cont);
        const double x0 = a.read_state<2>(4).body_displacement[0].x();
        CHECK(x0 == Approx(0.5 * a.frame_time(4)).epsilon(1e-12));
        for (std::size_t f = 0; f < b.frame_count(); ++f) {
            const double t = b.frame_time(f);
            CHECK(b.read_state<2>(f).body_displacement[0].x() ==
                  Approx(x0 + 0.2 * (t - a.frame_time(4))).epsilon(1e-12));
            CHECK(b.read_state<2>(f).body_velocity[0].x() == 0.2);
        }
    }
    // A wall raised at 0.5 and continued at −0.25, for every method that continues runs: its
    // point goes on from where the frame left it.
    const std::string wall = test::raised_wall_scene();
    for (const std::string method : {"md", "cd"}) {
        INFO(method << ", wall");
        const std::filesystem::path raised = dir / ("raised_" + method + ".h5");
        run_to(scene_from_text(wall, dir / "raised.toml"), method, raised);
        std::string lowered = wall;
        lowered.replace(lowered.find("velocity = [0, 0.5]"), 19, "velocity = [0, -0.25]");
        const std::filesystem::path cont = dir / ("lowered_" + method + ".h5");
        run_to(scene_from_text("from = \"" + raised.filename().string() + "\"\nfrom_frame = 4\n" +
                                   lowered,
                               dir / "lowered.toml"),
               method, cont);
        const RunReader b(cont);
        const std::vector<double> h = b.read_series("wall_0_displacement");
        const std::vector<double> time = b.read_series("time");
        REQUIRE(h.size() >= 6);
        for (std::size_t f = 0; f < h.size(); ++f) {
            CHECK(h[f] == Approx(0.2 - 0.25 * (time[f] - 0.4)).margin(1e-12));
        }
    }
    const std::string text = md_cell_scene();
    const std::filesystem::path full = dir / "drive_cell.h5";
    run_to(scene_from_text(text, dir / "drive_cell.toml"), "md", full);
    std::string slower = text;
    slower.replace(slower.find("shear_rate = 0.5"), 16, "shear_rate = 0.25");
    const std::filesystem::path cont = dir / "drive_cell_cont.h5";
    run_to(scene_from_text("from = \"drive_cell.h5\"\nfrom_frame = 4\n" + slower,
                           dir / "drive_cell_cont.toml"),
           "md", cont);
    const RunReader a(full), b(cont);
    const std::vector<double> before = a.read_series("cell_shear_displacement");
    const std::vector<double> after = b.read_series("cell_shear_displacement");
    const std::vector<double> time = b.read_series("time");
    // Δ grows by γ̇ L_1 dt on a cell of constant height 6.
    for (std::size_t f = 0; f < after.size(); ++f) {
        CHECK(after[f] ==
              Approx(before[4] + 0.25 * 6.0 * (time[f] - a.frame_time(4))).epsilon(1e-12));
    }
}
