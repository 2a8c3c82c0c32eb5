#include "problems/cli/picture_command.hpp"

#include "core/errors.hpp"
#include "core/run_reader.hpp"
#include "problems/cli/picture_script.hpp"
#include "problems/cli/report_text.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace grains {

namespace {

const std::array<const char*, 4> colours{"speed", "spin", "coordination", "none"};

[[noreturn]] void bad(const std::string& what) {
    throw SceneError("grains picture: " + what);
}

// Runs argv[0] with its arguments (no shell: paths need no quoting), stdout to /dev/null and
// stderr to the caller's, or both to /dev/null when quiet. Returns the exit status, or −1 if
// the program could not be started.
int run_program(const std::vector<std::string>& argv, bool quiet) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    if (quiet) {
        posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) {
        args.push_back(const_cast<char*>(a.c_str()));
    }
    args.push_back(nullptr);
    pid_t pid = -1;
    const int started = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (started != 0) {
        return -1;
    }
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) {
        return -1;
    }
    return WEXITSTATUS(status);
}

// "z:1.5:3" or "2:1.5:3": the slab's axis must be an axis of a 3D run, LOW < HIGH, finite.
void check_slab(const std::string& slab, int dimension) {
    if (slab.empty()) {
        return;
    }
    if (dimension != 3) {
        bad("--slab " + slab + ": a slab is for 3D runs; this run is " + std::to_string(dimension) +
            "D");
    }
    const std::size_t a = slab.find(':'), b = slab.find(':', a == std::string::npos ? a : a + 1);
    const auto form = [&] { bad("--slab " + slab + ": expected AXIS:LOW:HIGH, e.g. z:1.0:3.0"); };
    if (a == std::string::npos || b == std::string::npos || slab.find(':', b + 1) != slab.npos) {
        form();
    }
    const std::string axis = slab.substr(0, a);
    if (axis != "x" && axis != "y" && axis != "z" && axis != "0" && axis != "1" && axis != "2") {
        bad("--slab " + slab + ": the axis is x, y, z (or 0, 1, 2)");
    }
    double bounds[2];
    const std::string parts[2] = {slab.substr(a + 1, b - a - 1), slab.substr(b + 1)};
    for (int k = 0; k < 2; ++k) {
        char* end = nullptr;
        bounds[k] = std::strtod(parts[k].c_str(), &end);
        if (parts[k].empty() || *end != '\0' || !std::isfinite(bounds[k])) {
            form();
        }
    }
    if (!(bounds[0] < bounds[1])) {
        bad("--slab " + slab + ": LOW must be below HIGH");
    }
}

} // namespace

std::size_t checked_picture_frame(const PictureCommand& command) {
    bool known = false;
    for (const char* c : colours) {
        known = known || command.colour == c;
    }
    if (!known) {
        bad("unknown --colour '" + command.colour + "' (speed, spin, coordination or none)");
    }
    const std::string suffix = command.output.extension().string();
    if (suffix != ".png" && suffix != ".svg") {
        bad("--out " + command.output.string() + ": the file's suffix must be .png or .svg");
    }
    std::unique_ptr<RunReader> reader;
    try {
        reader = std::make_unique<RunReader>(command.run);
    } catch (const std::exception& e) {
        bad(command.run.string() + ": not a grains run file (" + e.what() + ")");
    }
    const auto frames = static_cast<long>(reader->frame_count());
    if (frames == 0) {
        bad(command.run.string() + " holds no frame");
    }
    if (command.frame >= frames || command.frame < -frames) {
        bad("frame " + std::to_string(command.frame) + " requested, " + command.run.string() +
            " holds " + std::to_string(frames) + " frames (0 to " + std::to_string(frames - 1) +
            ", or −1 to −" + std::to_string(frames) + " from the end)");
    }
    check_slab(command.slab, reader->dimension());
    return static_cast<std::size_t>(command.frame < 0 ? frames + command.frame : command.frame);
}

std::string draw_picture(const PictureCommand& command, std::size_t frame) {
    std::vector<std::string> argv{command.python,
                                  "-c",
                                  std::string(picture_script::force_chains),
                                  command.run.string(),
                                  "--frame",
                                  std::to_string(frame),
                                  "--out",
                                  command.output.string(),
                                  "--colour",
                                  command.colour};
    if (!command.slab.empty()) {
        argv.insert(argv.end(), {"--slab", command.slab});
    }
    if (run_program(argv, false) != 0) {
        // Python's own messages are above; say whether what it needs is there.
        if (run_program({command.python, "-c", "import h5py, matplotlib"}, true) != 0) {
            return command.python + " with h5py and matplotlib is needed to draw pictures "
                                    "(Debian: python3-h5py, python3-matplotlib)";
        }
        return "force_chains.py failed on " + command.run.string() + " (its message above)";
    }
    return {};
}

int picture_command(const PictureCommand& command, std::ostream& out) {
    const std::size_t frame = checked_picture_frame(command);
    const std::string failure = draw_picture(command, frame);
    if (!failure.empty()) {
        std::cerr << "grains picture: " << failure << '\n';
        return 2;
    }
    out << "picture: " << command.output.string() << " (frame " << frame << " of "
        << command.run.string() << ")\n";
    return 0;
}

} // namespace grains
