// Profiles averaged over the output interval ([measure] profile_every, core/measurements.hpp):
// on real md runs written to real HDF5 files, the interval mean is the mean of the instantaneous
// profiles of the same steps, one step an interval is the instantaneous profile bit for bit,
// sampling leaves the run's steps as they are (fused and unfused md, 1 and 2 threads), and the
// mean velocity of a sheared Lees–Edwards cell comes out linear.
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "solvers/registry.hpp"
#include "tests/support/walled_pack.hpp"

#include <catch2/catch.hpp>

#include <hdf5.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace grains;

namespace {

std::filesystem::path averaging_dir() {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_profile_average_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

// A dataset of the file, flattened, with its shape.
struct FlatDataset {
    std::vector<double> values;
    std::vector<hsize_t> shape;
    std::size_t row_size() const {
        std::size_t r = 1;
        for (std::size_t k = 1; k < shape.size(); ++k) {
            r *= static_cast<std::size_t>(shape[k]);
        }
        return r;
    }
};

FlatDataset read_flat(const std::filesystem::path& file, const std::string& path) {
    FlatDataset out;
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t space = H5Dget_space(d);
    out.shape.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, out.shape.data(), nullptr);
    std::size_t count = 1;
    for (const hsize_t s : out.shape) {
        count *= static_cast<std::size_t>(s);
    }
    out.values.resize(count);
    if (count > 0) {
        H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data());
    }
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
    return out;
}

const std::vector<std::string> averaged_profiles = {"solid_fraction", "velocity",
                                                    "velocity_fluctuation", "stress"};

// 10 × 10 frictional disks of diameters 1 … 1.09 on a square lattice of spacing 1 in a cell of
// side 10 sheared at γ̇ = 0.5 (md's fused pass: no load control, fewer than 2048 grains), or
// 6 × 6 of them under gravity between a floor and a servo lid (md's separate loops).
std::string sheared_cell(double duration, double interval, long every, double diameter = 1.0) {
    std::ostringstream s;
    s.precision(17);
    s << "dimension = 2\nduration = " << duration << "\noutput_interval = " << interval << R"(
[law]
kn = 1e4
friction = 0.5
restitution = 0.5
[md]
allow_initial_overlap = true
timestep = 1e-3
[cell]
lower = [0, 0]
upper = [10, 10]
shear_rate = 0.5
initial_mean_flow = true
[measure]
layer_thickness = 2
profile_every = )"
      << every << "\n";
    for (int k = 0; k < 100; ++k) {
        s << "[[grain]]\nposition = [" << 0.5 + k % 10 << ", " << 0.5 + k / 10 << "]\nvelocity = ["
          << 0.05 * std::sin(1.7 * k) << ", " << 0.05 * std::cos(2.3 * k)
          << "]\ndiameter = " << diameter + 0.01 * (k % 10) << "\ndensity = 1\n";
    }
    return s.str();
}

// The pack of tests/support/walled_pack.hpp (lid at 6.4 under a servo), its duration and
// interval set by overrides (run_text).
std::string servo_pack(long every) {
    std::ostringstream s;
    s << test::walled_pack(6, 8, 6.4) << "[measure]\nlayer_thickness = 1\nprofile_every = " << every
      << "\n";
    for (int k = 0; k < 36; ++k) {
        s << "[[grain]]\nposition = [" << 0.5 + k % 6 << ", " << 0.5 + k / 6 << "]\nvelocity = ["
          << 0.1 * std::sin(1.7 * k) << ", " << 0.1 * std::cos(2.3 * k)
          << "]\ndiameter = " << 1.0 + 0.01 * (k % 6) << "\ndensity = 1\n";
    }
    return s.str();
}

std::vector<std::string> timing(double duration, double interval) {
    std::ostringstream d, i;
    d.precision(17);
    i.precision(17);
    d << "duration=" << duration;
    i << "output_interval=" << interval;
    return {d.str(), i.str(), "md.timestep=1e-3"};
}

std::filesystem::path run_text(const std::string& text, const std::string& name, int threads = 1,
                               const std::vector<std::string>& overrides = {},
                               const std::string& method = "md") {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    const std::filesystem::path file = averaging_dir() / (name + ".h5");
    const Scene<2> scene = std::get<Scene<2>>(read_scene_text(text, name + ".toml", overrides));
    std::unique_ptr<Method<2>> md = make_method<2>(method, scene);
    RunOptions options;
    options.output = file;
    const RunResult<2> result = run<2>(scene, *md, options);
    omp_set_num_threads(saved);
    REQUIRE_FALSE(result.summary.failed);
    return file;
}

bool same_values(const FlatDataset& a, const FlatDataset& b) {
    if (a.shape != b.shape) {
        return false;
    }
    for (std::size_t k = 0; k < a.values.size(); ++k) {
        if (std::memcmp(&a.values[k], &b.values[k], sizeof(double)) != 0) {
            return false;
        }
    }
    return true;
}

bool same_series(const std::filesystem::path& a, const std::filesystem::path& b) {
    const RunReader x(a), y(b);
    if (x.series_names() != y.series_names()) {
        return false;
    }
    for (const std::string& name : x.series_names()) {
        const std::vector<double> p = x.read_series(name), q = y.read_series(name);
        if (p.size() != q.size() ||
            (!p.empty() && std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) != 0)) {
            return false;
        }
    }
    return true;
}

// Profile `name` of `mean` (intervals of 20 steps, 6 rows) against `each` (the same run written
// every 5 steps, 21 rows): each row past the first is the mean of 4 rows of `each`, to the
// round-off of a sum of 4 (the two runs' clocks differ by the round-off of k · interval); row 0,
// t = 0, has no interval and is the instant alone.
void check_means_of_four(const std::filesystem::path& mean, const std::filesystem::path& each,
                         const std::string& name) {
    INFO(name);
    const FlatDataset a = read_flat(mean, "/profiles/" + name);
    const FlatDataset b = read_flat(each, "/profiles/" + name);
    REQUIRE(a.shape[0] == 6);
    REQUIRE(b.shape[0] == 21);
    const std::size_t w = a.row_size();
    double largest = 0.0;
    for (double x : b.values) {
        largest = std::max(largest, std::abs(x));
    }
    for (std::size_t row = 1; row < 6; ++row) {
        for (std::size_t c = 0; c < w; ++c) {
            double sum = 0.0;
            for (std::size_t q = 4 * row - 3; q <= 4 * row; ++q) {
                sum += b.values[q * w + c];
            }
            INFO("row " << row << ", component " << c);
            CHECK(a.values[row * w + c] == Approx(sum / 4.0).margin(1e-9 * largest).epsilon(1e-9));
        }
    }
    for (std::size_t c = 0; c < w; ++c) {
        CHECK(a.values[c] == b.values[c]);
    }
}

} // namespace

TEST_CASE("profiles: the interval mean is the mean of the instantaneous profiles of its steps",
          "[core][measurements][profiles]") {
    // Intervals of 20 steps sampled every 5 steps (steps 5, 10, 15 and the instant, 20) against
    // the same run written every 5 steps with the instant alone: the same steps (the time step
    // 10⁻³ divides both intervals), so each mean is that of 4 rows of the second file, to the
    // round-off of a sum of 4 (the two runs' clocks differ by the round-off of k · interval).
    for (const bool fused : {true, false}) {
        INFO((fused ? "sheared cell (fused pass)" : "servo pack (separate loops)"));
        const std::string tag = fused ? "cell" : "pack";
        const auto run_scene = [&](double interval, long every, const std::string& name) {
            return fused ? run_text(sheared_cell(0.1, interval, every), tag + name)
                         : run_text(servo_pack(every), tag + name, 1, timing(0.1, interval));
        };
        const std::filesystem::path mean = run_scene(0.02, 5, "_mean");
        const std::filesystem::path each = run_scene(0.005, 0, "_each");
        for (const std::string& name : averaged_profiles) {
            check_means_of_four(mean, each, name);
        }
        // The means differ from the instants' profiles: the samples mattered.
        const FlatDataset a = read_flat(mean, "/profiles/velocity");
        const FlatDataset b = read_flat(each, "/profiles/velocity");
        double apart = 0.0;
        for (std::size_t c = 0; c < a.row_size(); ++c) {
            apart = std::max(
                apart, std::abs(a.values[5 * a.row_size() + c] - b.values[20 * a.row_size() + c]));
        }
        CHECK(apart > 1e-6);
        // Sampling leaves the run's steps as they were: the series of a run without samples.
        CHECK(same_series(mean, run_scene(0.02, 0, "_none")));
    }
}

TEST_CASE("profiles: cd's grain profiles are the mean of the instants of its steps",
          "[core][measurements][profiles][cd]") {
    // The servo pack by cd at Δt = 10⁻³, intervals of 20 steps sampled every 5 against the run
    // written every 5 steps: Φ, velocity and δv are the means of 4 rows (cd's contact stress is
    // its percussions' interval mean, averaged by cd itself, and is left out here).
    auto timed = [](double interval) {
        std::vector<std::string> t = timing(0.1, interval);
        t.back() = "cd.timestep=1e-3"; // in place of md's step
        return t;
    };
    const std::filesystem::path mean = run_text(servo_pack(5), "cd_mean", 1, timed(0.02), "cd");
    const std::filesystem::path each = run_text(servo_pack(0), "cd_each", 1, timed(0.005), "cd");
    for (const std::string name : {"solid_fraction", "velocity", "velocity_fluctuation"}) {
        check_means_of_four(mean, each, name);
    }
    // The means differ from the instants' profiles: the samples mattered.
    const FlatDataset a = read_flat(mean, "/profiles/velocity");
    const FlatDataset b = read_flat(each, "/profiles/velocity");
    double apart = 0.0;
    for (std::size_t row = 1; row < 6; ++row) {
        for (std::size_t c = 0; c < a.row_size(); ++c) {
            apart = std::max(apart, std::abs(a.values[row * a.row_size() + c] -
                                             b.values[4 * row * a.row_size() + c]));
        }
    }
    CHECK(apart > 1e-6);
    // Sampling leaves cd's steps as they were.
    CHECK(same_series(mean, run_text(servo_pack(0), "cd_none", 1, timed(0.02), "cd")));
}

TEST_CASE("profiles: one step an interval is the instantaneous profile, bit for bit; 1 and 2 "
          "threads agree",
          "[core][measurements][profiles]") {
    const std::filesystem::path sampled =
        run_text(servo_pack(1), "step_sampled", 1, timing(0.02, 1e-3));
    const std::filesystem::path instant =
        run_text(servo_pack(0), "step_instant", 1, timing(0.02, 1e-3));
    for (const std::string& name : averaged_profiles) {
        INFO(name);
        CHECK(same_values(read_flat(sampled, "/profiles/" + name),
                          read_flat(instant, "/profiles/" + name)));
    }
    const std::filesystem::path one = run_text(sheared_cell(0.1, 0.02, 3), "threads_1", 1);
    const std::filesystem::path two = run_text(sheared_cell(0.1, 0.02, 3), "threads_2", 2);
    for (const std::string& name : averaged_profiles) {
        INFO(name);
        CHECK(
            same_values(read_flat(one, "/profiles/" + name), read_flat(two, "/profiles/" + name)));
    }
    CHECK(same_series(one, two));
}

TEST_CASE("profiles: the mean velocity across a sheared Lees–Edwards cell is linear",
          "[core][measurements][profiles]") {
    // Simple shear at γ̇ = 0.5 from the affine flow of disks of diameters 0.85 … 0.94 (Φ ≈ 0.6,
    // a dense collisional flow, homogeneous in a cell of 10 diameters): the interval's mean
    // velocity of the 5 layers lies on a line of slope γ̇ within the fluctuations the mean
    // leaves, and the mean over 100 samples lies closer to that line than the instant's does.
    const std::filesystem::path file = run_text(sheared_cell(4.0, 1.0, 10, 0.85), "couette");
    const std::filesystem::path instant =
        run_text(sheared_cell(4.0, 1.0, 0, 0.85), "couette_instant");
    const FlatDataset v = read_flat(file, "/profiles/velocity");
    const FlatDataset v0 = read_flat(instant, "/profiles/velocity");
    const FlatDataset lower = read_flat(file, "/profiles/lower");
    const FlatDataset upper = read_flat(file, "/profiles/upper");
    const std::size_t N = static_cast<std::size_t>(v.shape[1]);
    REQUIRE(N == 5);
    double misfit = 0.0, misfit_instant = 0.0;
    for (std::size_t row = 1; row < v.shape[0]; ++row) {
        const double h = (upper.values[row] - lower.values[row]) / static_cast<double>(N);
        // Least-squares line of v_x against the layers' centres.
        double sy = 0.0, sv = 0.0, syy = 0.0, syv = 0.0;
        for (std::size_t k = 0; k < N; ++k) {
            const double y = lower.values[row] + (static_cast<double>(k) + 0.5) * h;
            const double vx = v.values[(row * N + k) * 2];
            sy += y;
            sv += vx;
            syy += y * y;
            syv += y * vx;
        }
        const double n = static_cast<double>(N);
        const double slope = (syv / n - sy / n * sv / n) / (syy / n - sy / n * sy / n);
        const double intercept = sv / n - slope * sy / n;
        INFO("row " << row << ": slope " << slope);
        CHECK(slope == Approx(0.5).epsilon(0.02));
        for (std::size_t k = 0; k < N; ++k) {
            const double y = lower.values[row] + (static_cast<double>(k) + 0.5) * h;
            const double fit = intercept + slope * y;
            misfit += std::pow(v.values[(row * N + k) * 2] - fit, 2);
            misfit_instant += std::pow(v0.values[(row * N + k) * 2] - fit, 2);
        }
    }
    // γ̇ L = 5 across the cell: the mean's residuals are about a thousandth of it (measured
    // 0.0055, the instants' 0.0088).
    const double rows = static_cast<double>(v.shape[0] - 1) * static_cast<double>(N);
    CHECK(std::sqrt(misfit / rows) < 0.01 * 5.0);
    CHECK(misfit < misfit_instant);
}
