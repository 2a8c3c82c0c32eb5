#include "core/run_reader.hpp"
#include "core/run_writer.hpp"
#include "tests/core/run_file_support.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <fstream>

using namespace grains;
using namespace grains::test;

namespace {

// Writes `frames` frames (contacts with gap and status on even frames, none every fifth) and
// reads everything back, comparing bit for bit.
template <int D>
void check_round_trip(std::size_t n, std::size_t walls, bool periodic, std::size_t frames) {
    ScratchFolder folder("round_trip_" + std::to_string(D) + "_" + std::to_string(n));
    const std::filesystem::path file = folder / "run.h5";
    const Scene<D> scene = run_scene<D>(n, walls, periodic);
    {
        RunWriter<D> writer(file, scene, "md", run_series_names());
        for (std::size_t k = 0; k < frames; ++k) {
            writer.write_frame(run_state<D>(n, walls, k), run_contacts<D>(n, walls, k, k % 2 == 0));
            writer.append_series(run_series_time(k), run_series_values(k));
        }
        writer.finish("completed");
    }
    const RunReader run(file);
    CHECK(run.dimension() == D);
    CHECK(run.method() == "md");
    CHECK(run.status() == "completed");
    CHECK(run.version() == GRAINS_VERSION);
    CHECK(run.scene_text() == scene.source_text);
    CHECK(run.overrides() == "");
    CHECK(run.seed() == scene.seed);
    CHECK(run.grain_count() == n);
    CHECK(run.wall_count() == walls);
    REQUIRE(run.frame_count() == frames);

    const GrainProperties g = run.grain_properties();
    CHECK(same_bytes(g.diameter, scene.grains.diameter));
    CHECK(same_bytes(g.density, scene.grains.density));
    CHECK(same_bytes(g.mass, scene.grains.mass));
    CHECK(same_bytes(g.inertia, scene.grains.inertia));
    CHECK(g.fixed == scene.grains.fixed);
    const std::vector<Wall<D>> w = run.walls<D>();
    REQUIRE(w.size() == walls);
    for (std::size_t k = 0; k < walls; ++k) {
        CHECK(w[k].point == scene.walls[k].point);
        CHECK(w[k].normal == scene.walls[k].normal);
        CHECK(w[k].velocity == scene.walls[k].velocity);
    }
    const Box<D> box = run.box<D>();
    CHECK(box.defined);
    CHECK(box.lower == scene.box.lower);
    CHECK(box.upper == scene.box.upper);
    CHECK(box.periodic == scene.box.periodic);

    for (std::size_t k = 0; k < frames; ++k) {
        const State<D> expected = run_state<D>(n, walls, k);
        CHECK(run.frame_time(k) == expected.time);
        CHECK(identical(run.read_state<D>(k), expected));
        const FrameContacts<D> contacts = run.read_contacts<D>(k);
        CHECK(identical(contacts, run_contacts<D>(n, walls, k, k % 2 == 0)));
    }
    REQUIRE(run.series_names() == run_series_names());
    REQUIRE(run.series_length() == frames);
    const std::vector<double> time = run.read_series("time");
    const std::vector<double> contacts = run.read_series("contacts");
    for (std::size_t r = 0; r < frames; ++r) {
        CHECK(time[r] == run_series_time(r));
        CHECK(contacts[r] == run_series_values(r)[1]);
    }
}

std::string error_of(const std::function<void()>& call) {
    try {
        call();
    } catch (const RunFileError& e) {
        return e.what();
    }
    return "(no RunFileError)";
}

} // namespace

TEST_CASE("a 2D run reads back bit for bit", "[core][output]") {
    // Walls, a periodic axis with image counters, contacts with and without optional fields,
    // and empty contact sets (every fifth frame).
    check_round_trip<2>(50, 2, /*periodic=*/true, 7);
}

TEST_CASE("a 3D run reads back bit for bit", "[core][output]") {
    check_round_trip<3>(40, 1, /*periodic=*/true, 6);
}

TEST_CASE("a run of zero grains and no walls reads back", "[core][output]") {
    check_round_trip<3>(0, 0, /*periodic=*/false, 3);
    check_round_trip<2>(0, 0, /*periodic=*/false, 2);
}

TEST_CASE("a run without box or series reads back", "[core][output]") {
    ScratchFolder folder("bare");
    Scene<2> scene = run_scene<2>(3, 0, false);
    scene.box = Box<2>{};
    {
        RunWriter<2> writer(folder / "run.h5", scene, "free", {});
        writer.write_frame(run_state<2>(3, 0, 0), FrameContacts<2>{});
        writer.append_series(0.5, {});
        writer.finish("completed");
    }
    const RunReader run(folder / "run.h5");
    CHECK_FALSE(run.box<2>().defined);
    CHECK(run.series_names().empty());
    CHECK(run.series_length() == 1);
    CHECK(run.read_series("time") == std::vector<double>{0.5});
    CHECK(run.read_contacts<2>(0).size() == 0);
    CHECK(run.read_contacts<2>(0).gap.empty());
    CHECK(run.walls<2>().empty());
}

TEST_CASE("reader errors name the file and what is wrong", "[core][output]") {
    ScratchFolder folder("reader_errors");
    const std::filesystem::path missing = folder / "missing.h5";
    CHECK(error_of([&] { RunReader run(missing); }) ==
          "run file '" + missing.string() + "' does not exist");

    const std::filesystem::path text = folder / "scene.toml";
    std::ofstream(text) << "dimension = 2\n";
    CHECK(error_of([&] { RunReader run(text); }) ==
          "run file '" + text.string() + "' is not an HDF5 file");

    const std::filesystem::path other = folder / "other.h5";
    const hid_t f = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(f >= 0);
    H5Fclose(f);
    CHECK(error_of([&] { RunReader run(other); }) ==
          "run file '" + other.string() +
              "' is not a grains run: no 'layout' attribute at the root");

    const std::filesystem::path file = folder / "run.h5";
    {
        RunWriter<2> writer(file, run_scene<2>(4, 0, false), "md", {"e"});
        writer.write_frame(run_state<2>(4, 0, 0), run_contacts<2>(4, 0, 0, false));
        writer.write_frame(run_state<2>(4, 0, 1), run_contacts<2>(4, 0, 1, false));
        writer.finish("completed");
    }
    const RunReader run(file);
    CHECK(error_of([&] { (void)run.read_state<2>(2); }) ==
          "run file '" + file.string() + "': frame 2 requested, the file holds 2 frames");
    CHECK(error_of([&] { (void)run.frame_time(7); }).find("frame 7 requested") !=
          std::string::npos);
    CHECK(error_of([&] { (void)run.read_state<3>(0); }) ==
          "run file '" + file.string() + "': holds a 2D run, read_state<3> reads 3D");
    CHECK(error_of([&] { (void)run.read_contacts<3>(0); }).find("holds a 2D run") !=
          std::string::npos);
    CHECK(error_of([&] { (void)run.read_series("pressure"); }) ==
          "run file '" + file.string() + "': no series 'pressure' (series: time, e)");
}

TEST_CASE("the reader refuses newer layouts and wrong shapes", "[core][output]") {
    ScratchFolder folder("reader_corrupt");
    const std::filesystem::path file = folder / "run.h5";
    {
        RunWriter<3> writer(file, run_scene<3>(4, 0, false), "md", {"e"});
        writer.write_frame(run_state<3>(4, 0, 0), run_contacts<3>(4, 0, 0, false));
        const std::array<double, 1> e{1.0};
        writer.append_series(0.0, e);
        writer.append_series(0.1, e);
        writer.finish("completed");
    }
    // Damage the file with the HDF5 library itself, as another program could.
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    // One series a row longer than the others: the reader uses the common length.
    const hid_t series = H5Dopen2(f, "/series/e", H5P_DEFAULT);
    const std::array<hsize_t, 1> longer{3};
    REQUIRE(H5Dset_extent(series, longer.data()) >= 0);
    H5Dclose(series);
    // A frame dataset of the wrong shape.
    REQUIRE(H5Ldelete(f, "/frames/000000/velocity", H5P_DEFAULT) >= 0);
    const std::array<hsize_t, 2> dims{3, 3};
    const hid_t space = H5Screate_simple(2, dims.data(), nullptr);
    const hid_t velocity = H5Dcreate2(f, "/frames/000000/velocity", H5T_NATIVE_DOUBLE, space,
                                      H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(velocity);
    H5Sclose(space);
    H5Fclose(f);

    {
        const RunReader run(file);
        CHECK(run.series_length() == 2);
        CHECK(run.read_series("e").size() == 2);
        CHECK(error_of([&] { (void)run.read_state<3>(0); }) ==
              "run file '" + file.string() +
                  "': dataset /frames/000000/velocity has shape (3 × 3), expected (4 × 3)");
    }

    const hid_t g = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(g >= 0);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const std::int64_t future = run_file_layout + 1;
    const hid_t layout = H5Aopen(g, "layout", H5P_DEFAULT);
    REQUIRE(H5Awrite(layout, H5T_NATIVE_INT64, &future) >= 0);
    H5Aclose(layout);
    H5Sclose(scalar);
    H5Fclose(g);
    CHECK(error_of([&] { RunReader run(file); }) ==
          "run file '" + file.string() + "': layout 2, this build reads layouts 1 to 1");
}

TEST_CASE("a frame's boundary, cell and method history read back bit for bit",
          "[core][output][restart]") {
    ScratchFolder folder("history");
    const Scene<3> scene = run_scene<3>(4, 2, true);
    State<3> s = run_state<3>(4, 2, 1);
    s.wall_velocity[1] = Vec<3>(0.1, -0.2, 1.0 / 3.0);
    s.wall_force[0] = Vec<3>(std::nextafter(1.0, 2.0), 0.0, -7.5);
    s.cell.lower = Vec<3>(-0.1, 0.0, 0.2);
    s.cell.upper = Vec<3>(10.0, 10.0 / 3.0, 9.0);
    s.cell.periodic = {true, false, true};
    s.cell.length_rate = Vec<3>(1e-3, 0.0, -2e-3);
    s.cell.shear_rate = 0.7;
    s.cell.shear_offset = -1.0 / 7.0;
    s.cell.shear_wraps = -3;
    s.cell.measured_stress = Vec<3>(1.5, 2.5, 0.1);
    MethodHistory history;
    history.method = "md";
    history.keys = {{0, 1, {0, 1, 0}}, {1, 5, {0, 0, 0}}, {2, 3, {-1, 0, 1}}};
    history.put("contact_spring",
                std::vector<Vec<3>>{Vec<3>(0.1, 0.2, 0.3), Vec<3>::Zero(), Vec<3>(-1, 1e-300, 3)});
    history.put_scalar<double>("step", 123456789012.0);
    {
        RunWriter<3> writer(folder / "run.h5", scene, "md", {});
        writer.write_frame(s, FrameContacts<3>{}, {}, history);
        writer.write_frame(s, FrameContacts<3>{});
        writer.finish("completed");
    }
    const RunReader run(folder / "run.h5");
    const State<3> r = run.read_state<3>(0);
    CHECK(same_bytes(r.wall_velocity, s.wall_velocity));
    CHECK(same_bytes(r.wall_force, s.wall_force));
    CHECK(r.cell.lower == s.cell.lower);
    CHECK(r.cell.upper == s.cell.upper);
    CHECK(r.cell.periodic == s.cell.periodic);
    CHECK(r.cell.length_rate == s.cell.length_rate);
    CHECK(r.cell.shear_rate == s.cell.shear_rate);
    CHECK(r.cell.shear_offset == s.cell.shear_offset);
    CHECK(r.cell.shear_wraps == s.cell.shear_wraps);
    CHECK(r.cell.measured_stress == s.cell.measured_stress);
    const MethodHistory h = run.read_history(0);
    CHECK(h.method == "md");
    CHECK(h.keys == history.keys);
    CHECK(same_bytes(h.get<Vec<3>>("contact_spring", 3), history.get<Vec<3>>("contact_spring", 3)));
    CHECK(h.get_scalar<std::uint64_t>("step") == 123456789012u);
    CHECK_THROWS_WITH(h.get<Vec<3>>("contact_spring", 4),
                      "history array 'contact_spring' has 3 × 3 values, expected 4 × 3");
    CHECK_THROWS_WITH(h.find("percussion"), "the md history has no array 'percussion'");
    // A frame written without a history has none; its counters are not mistaken for one.
    CHECK(run.read_history(1).empty());
    CHECK(run.grain_count_names(0).empty());
}
