#pragma once
// The scene-file reader: TOML (toml++) → Scene<2> or Scene<3>. Every key of the contract in
// docs/scene-file.md is read here with its type and range; unknown keys are errors; errors are
// SceneError naming file:line:column, the table and key, and what was expected.
//
// Command-line overrides (`--set key=value`) are applied to the parsed document before it is
// read, so they go through exactly the same checks (core/scene_overrides.hpp).
#include "core/scene.hpp"

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <variant>

namespace grains {

using AnyScene = std::variant<Scene<2>, Scene<3>>;

// Reads and validates a scene file; `overrides` are "key=value" strings.
AnyScene read_scene_file(const std::filesystem::path& path,
                         std::span<const std::string> overrides = {});

// The same from text already in memory; `source_name` is what messages call the file.
AnyScene read_scene_text(std::string_view text, std::string_view source_name,
                         std::span<const std::string> overrides = {});

int dimension_of(const AnyScene& scene);

} // namespace grains
