#pragma once
// The subcommands of the `grains` program (problems/cli/main.cpp parses the command line and
// maps the outcome to the exit code: 0 success, 1 bad input, 2 run failure).
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace grains {

struct RunCommand {
    std::filesystem::path scene;
    std::string method;
    std::filesystem::path output;       // default: <scene stem>-<method>.h5
    std::vector<std::string> overrides; // --set key=value
    bool quiet = false;
};

struct DemoCommand {
    std::filesystem::path directory = "."; // demo-<method>.h5 files go there
    bool quiet = false;
    bool plane_shear = true; // then the built-in plane shear, compared (DIR/plane-shear/)
};

// Each returns the exit code; SceneError (exit 1) propagates to the caller.
int run_command(const RunCommand& command, std::ostream& out);
int check_command(const std::filesystem::path& scene, const std::vector<std::string>& overrides,
                  std::ostream& out);
int demo_command(const DemoCommand& command, std::ostream& out);

} // namespace grains
