// libFuzzer target: the scene reader with --set overrides (docs/fuzzing.md).
//
// The input is a scene file's text. Its comment lines of the form `#--set key=value` are also
// applied as overrides, so that the seeds stay valid TOML and the mutations reach the override
// parser and the overridden keys. A SceneError (or any std::exception) is the reader refusing
// bad input, as `grains check` does with exit 1; crashes, sanitizer reports, leaks and hangs are
// findings.
#include "core/scene_reader.hpp"

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

namespace {

std::vector<std::string> overrides_of(std::string_view text) {
    constexpr std::string_view marker = "#--set ";
    std::vector<std::string> overrides;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string_view::npos) {
            end = text.size();
        }
        const std::string_view line = text.substr(start, end - start);
        if (line.substr(0, marker.size()) == marker) {
            overrides.emplace_back(line.substr(marker.size()));
        }
        start = end + 1;
    }
    return overrides;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::vector<std::string> overrides = overrides_of(text);
    try {
        const grains::AnyScene scene = grains::read_scene_text(text, "fuzz.toml", overrides);
        (void)grains::dimension_of(scene);
    } catch (const std::exception&) {
        // Refused as bad input: what the program does too.
    }
    return 0;
}
