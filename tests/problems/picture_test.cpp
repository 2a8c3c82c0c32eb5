// grains picture on real run files: a PNG, an SVG with one segment per force-bearing contact
// (and one more for each contact across a periodic face), a 3D slab, and the errors.
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/run_writer.hpp"
#include "core/scene_reader.hpp"
#include "problems/cli/picture_command.hpp"
#include "problems/cli/validate_pictures.hpp"
#include "problems/compare/compare.hpp"
#include "solvers/registry.hpp"
#include "tests/support/lattice_scenes.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

using namespace grains;

namespace {

std::filesystem::path picture_scratch(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_picture_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

bool matplotlib_missing() {
    return std::system("/usr/bin/python3 -c 'import h5py, matplotlib' >/dev/null 2>&1") != 0;
}

template <int D>
std::filesystem::path md_run(const std::string& text, const std::string& name) {
    const AnyScene any = read_scene_text(text, name + ".toml");
    const Scene<D>& scene = std::get<Scene<D>>(any);
    std::unique_ptr<Method<D>> md = make_method<D>("md", scene);
    RunOptions options;
    options.output = picture_scratch(name + ".h5");
    REQUIRE_FALSE(run<D>(scene, *md, options).summary.failed);
    return options.output;
}

// The paths of the SVG group with this id (matplotlib writes a collection as a group holding one
// <path> per member).
std::size_t paths_in_group(const std::string& svg, const std::string& id) {
    const std::size_t start = svg.find("<g id=\"" + id + "\">");
    if (start == std::string::npos) {
        return 0;
    }
    const std::size_t end = svg.find("</g>", start);
    std::size_t n = 0;
    for (std::size_t at = svg.find("<path", start); at < end; at = svg.find("<path", at + 1)) {
        ++n;
    }
    return n;
}

// Contacts of a frame with a normal force, those across a periodic face, and those whose two
// centres (the second one at x_j + s ⊙ L) lie in low ≤ x_axis < high.
struct ForceCount {
    std::size_t bearing = 0, crossing = 0, in_slab = 0;
};

template <int D>
ForceCount count_forces(const std::filesystem::path& file, int axis = 0, double low = 0,
                        double high = 0) {
    const RunReader reader(file);
    const std::size_t k = reader.frame_count() - 1;
    const State<D> s = reader.read_state<D>(k);
    const FrameContacts<D> c = reader.read_contacts<D>(k);
    const Box<D> box = reader.box<D>();
    ForceCount r;
    for (std::size_t m = 0; m < c.i.size(); ++m) {
        if (std::abs(c.force[m].dot(c.normal[m])) == 0.0) {
            continue;
        }
        ++r.bearing;
        if (c.j[m] < reader.grain_count()) {
            r.crossing += std::any_of(c.shift[m].begin(), c.shift[m].end(),
                                      [](std::int32_t x) { return x != 0; });
            const Vec<D> far = s.position[c.j[m]] + box.offset(c.shift[m]);
            const double a = s.position[c.i[m]][axis], b = far[axis];
            r.in_slab += a >= low && a < high && b >= low && b < high;
        }
    }
    return r;
}

struct PictureCli {
    int code = -1;
    std::string err;
};

PictureCli grains_picture(const std::string& arguments) {
    const std::filesystem::path err = picture_scratch("stderr.txt");
    const std::string line =
        std::string(GRAINS_CLI) + " picture " + arguments + " >/dev/null 2>" + err.string();
    const int status = std::system(line.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, test::read_text(err)};
}

} // namespace

TEST_CASE("grains picture: a sheared 2D run as PNG and as SVG, one segment per loaded contact",
          "[problems][picture]") {
    if (matplotlib_missing()) {
        WARN("skipped: /usr/bin/python3 with h5py and matplotlib is not installed");
        return;
    }
    const std::filesystem::path file = md_run<2>(test::plane_shear_scene(0.002), "shear");
    const ForceCount forces = count_forces<2>(file);
    // Every lattice contact along x is compressed, with one per row across the periodic face;
    // the vertical contacts carry the servo wall's load.
    REQUIRE(forces.bearing >= 80);
    REQUIRE(forces.crossing >= 8);

    PictureCommand command;
    command.run = file;
    command.output = picture_scratch("shear.png");
    std::ostringstream out;
    REQUIRE(picture_command(command, out) == 0);
    const std::string png = test::read_text(command.output);
    REQUIRE(png.size() > 1000);
    CHECK(png.substr(0, 8) == "\x89PNG\r\n\x1a\n");

    command.output = picture_scratch("shear.svg");
    command.colour = "coordination";
    REQUIRE(picture_command(command, out) == 0);
    const std::string svg = test::read_text(command.output);
    CHECK(svg.find("<svg") != std::string::npos);
    CHECK(paths_in_group(svg, "force_chains") == forces.bearing);
    CHECK(paths_in_group(svg, "force_chains_images") == forces.crossing);
    CHECK(out.str().find("frame 2 of") != std::string::npos); // the last of frames 0, 1, 2

    // Frames count from 0, negative ones from the end.
    command.frame = 0;
    CHECK(checked_picture_frame(command) == 0);
    command.frame = -3;
    CHECK(checked_picture_frame(command) == 0);
    command.frame = -1;
    CHECK(checked_picture_frame(command) == 2);
    std::filesystem::remove_all(picture_scratch("").parent_path());
}

TEST_CASE("grains picture: a 3D run drawn as a slab, by default the central one",
          "[problems][picture]") {
    if (matplotlib_missing()) {
        WARN("skipped: /usr/bin/python3 with h5py and matplotlib is not installed");
        return;
    }
    const std::filesystem::path file = md_run<3>(test::compressed_cube_scene(), "cube");
    // Layers at z = 0.49 + 0.98 k; the default slab is 1.96 ± 1 (mean diameter 1): two layers
    // and the contacts within and between them, 2 × 32 + 16 = 80 of the lattice's 192.
    const ForceCount central = count_forces<3>(file, 2, 0.96, 2.96);
    CHECK(central.in_slab == 80);
    PictureCommand command;
    command.run = file;
    command.output = picture_scratch("cube.svg");
    std::ostringstream out;
    REQUIRE(picture_command(command, out) == 0);
    CHECK(paths_in_group(test::read_text(command.output), "force_chains") == central.in_slab);

    // One layer normal to x: its 32 in-plane contacts.
    command.slab = "x:0:0.9";
    REQUIRE(picture_command(command, out) == 0);
    const ForceCount layer = count_forces<3>(file, 0, 0.0, 0.9);
    CHECK(layer.in_slab == 32);
    CHECK(paths_in_group(test::read_text(command.output), "force_chains") == layer.in_slab);
    std::filesystem::remove_all(picture_scratch("").parent_path());
}

TEST_CASE("grains picture: a file that is not a run, a frame out of range, an unknown colour "
          "exit 1 with one line",
          "[problems][picture]") {
    const std::filesystem::path file = md_run<2>(test::plane_shear_scene(0.002), "errors");
    const std::filesystem::path text = picture_scratch("not_a_run.h5");
    std::ofstream(text) << "not HDF5\n";
    const std::string out = " --out " + picture_scratch("x.png").string();
    struct Case {
        std::string arguments, expected;
    };
    const Case cases[] = {
        {text.string() + out, "not a grains run file"},
        {file.string() + out + " --frame 3", "frame 3 requested"},
        {file.string() + out + " --frame -4", "frame -4 requested"},
        {file.string() + out + " --colour pink", "unknown --colour 'pink'"},
        {file.string() + " --out x.jpg", "suffix must be .png or .svg"},
        {file.string() + out + " --slab z:0:1", "a slab is for 3D runs"},
    };
    for (const Case& c : cases) {
        const PictureCli o = grains_picture(c.arguments);
        INFO(c.arguments << "\n" << o.err);
        CHECK(o.code == 1);
        CHECK_THAT(o.err, Catch::Contains(c.expected));
        CHECK(std::count(o.err.begin(), o.err.end(), '\n') == 1);
    }
    CHECK_FALSE(std::filesystem::exists(picture_scratch("x.png")));
    std::filesystem::remove_all(picture_scratch("").parent_path());
}

TEST_CASE("grains compare: the predicted I and κ in the header, a force-chain picture per method",
          "[problems][picture]") {
    if (matplotlib_missing()) {
        WARN("skipped: /usr/bin/python3 with h5py and matplotlib is not installed");
        return;
    }
    const std::filesystem::path scene = picture_scratch("compare_shear.toml");
    std::ofstream(scene) << test::plane_shear_scene(0.002);
    CompareCommand command;
    command.scene = scene;
    command.methods = {"md"};
    command.directory = picture_scratch("compare");
    command.quiet = true;
    std::ostringstream out;
    REQUIRE(compare_command(command, out) == 0);
    const std::string report = test::read_text(command.directory / "report.md");
    INFO(report);
    CHECK_THAT(report, Catch::Contains("| I (predicted) | 0.025 |"));
    CHECK_THAT(report, Catch::Contains("| κ (predicted) | 10000 |"));
    CHECK_THAT(report, Catch::Contains("## Regime: predicted and measured"));
    CHECK_THAT(report, Catch::Contains("| I | 0.025 |"));
    CHECK_THAT(report, Catch::Contains("![md: force chains of the last frame]"));
    const std::string png = test::read_text(command.directory / "compare_shear-md-forces.png");
    CHECK(png.substr(0, 8) == "\x89PNG\r\n\x1a\n");
    std::filesystem::remove_all(picture_scratch("").parent_path());
}

TEST_CASE("grains picture: a branch that the file's box does not close is rebuilt from the normal",
          "[problems][picture]") {
    if (matplotlib_missing()) {
        WARN("skipped: /usr/bin/python3 with h5py and matplotlib is not installed");
        return;
    }
    // Two disks (d = 0.8) touching across the periodic face y = 0 of a 4 × 4 box through a
    // Lees–Edwards offset of 1.5 the file does not hold: x_j + s ⊙ L − x_i = (1.5, −0.8) is not
    // a contact; the normal (0, −1) and r_i + r_j = 0.8 give the branch (0, −0.8).
    const AnyScene any = read_scene_text(R"(dimension = 2
duration = 1
output_interval = 1
[box]
lower = [0, 0]
upper = [4, 4]
periodic = [true, true]
[[grain]]
position = [1.0, 0.3]
diameter = 0.8
density = 1
[[grain]]
position = [2.5, 3.5]
diameter = 0.8
density = 1
)",
                                         "sheared.toml");
    const Scene<2>& scene = std::get<Scene<2>>(any);
    const std::filesystem::path file = picture_scratch("sheared.h5");
    {
        RunWriter<2> writer(file, scene, "md", {});
        FrameContacts<2> contacts;
        contacts.i = {0};
        contacts.j = {1};
        contacts.shift = {{0, -1}};
        contacts.normal = {Vec<2>(0.0, -1.0)};
        contacts.force = {Vec<2>(0.0, -2.0)};
        writer.write_frame(scene.initial, contacts);
        writer.finish("completed");
    }
    PictureCommand command;
    command.run = file;
    command.output = picture_scratch("sheared.svg");
    std::ostringstream out;
    REQUIRE(picture_command(command, out) == 0);
    const std::string svg = test::read_text(command.output);
    const std::size_t group = svg.find("<g id=\"force_chains\">");
    REQUIRE(group != std::string::npos);
    std::istringstream path(svg.substr(svg.find("d=\"M ", group) + 5));
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    std::string l;
    path >> x0 >> y0 >> l >> x1 >> y1;
    REQUIRE(l == "L");
    // Vertical on the page, 0.8 long (in points: the picture's scale, > 0).
    CHECK(std::abs(x1 - x0) < 1e-3 * std::abs(y1 - y0));
    CHECK(std::abs(y1 - y0) > 1.0);
    std::filesystem::remove_all(picture_scratch("").parent_path());
}

TEST_CASE("grains validate: a case's runs give a force-chain picture and profile plots",
          "[problems][picture]") {
    CHECK_FALSE(can_draw_pictures("/nonexistent/python3"));
    if (matplotlib_missing()) {
        WARN("skipped: /usr/bin/python3 with h5py and matplotlib is not installed");
        return;
    }
    // The plane shear of the compare test, with profiles: one md run, as a case leaves it.
    const std::filesystem::path run =
        md_run<2>(test::plane_shear_scene(0.002) + "[measure]\nlayer_thickness = 2\n", "case_md");
    const std::filesystem::path dir = picture_scratch("validate");
    std::filesystem::create_directories(dir);
    const auto before = std::filesystem::file_time_type::min();
    REQUIRE(runs_written_since(run.parent_path(), before) == std::vector{run});
    ReportDocument doc;
    case_pictures("/usr/bin/python3", "cross/case", {run}, dir, doc);
    const std::string report = doc.markdown();
    INFO(report);
    CHECK_THAT(report, Catch::Contains("](cross-case-md-forces.png)"));
    CHECK_THAT(report, Catch::Contains("](cross-case-profiles.png)"));
    for (const char* png : {"cross-case-md-forces.png", "cross-case-profiles.png"}) {
        CHECK(test::read_text(dir / png).substr(0, 8) == "\x89PNG\r\n\x1a\n");
    }
    std::filesystem::remove_all(picture_scratch("").parent_path());
}
