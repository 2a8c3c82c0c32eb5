#pragma once
// `[[stage]]` tables of a scene file (docs/scene-file.md, "Stages"): read, and each stage's
// scene checked against the one before it.
//
// A stage is `start = t` (an output instant k · output_interval, 0 < t < duration, later than
// the stage before) and `set = ["key=value", …]`, overrides in the `--set` syntax
// (core/scene_overrides.hpp). Stage k's scene is the scene file read again with the command
// line's overrides and those of stages 1 … k, in order, so that every value passes the reader's
// usual checks; messages about it start with "[[stage]] k: ".
//
// What a run carries over from one stage to the next cannot change: the dimension, duration and
// output interval, the grains (count, diameters, masses, fixed or glued), the walls' count,
// points, normals and control (imposed or a load), the rigid bodies' count and axis controls, the
// periodic axes, `from`, `[measure]`, and the stages themselves. The method is the run's
// (`--method`), the same in every stage.
#include "core/scene.hpp"

#include <toml++/toml.h>

#include <span>
#include <string>
#include <vector>

namespace grains {

// Reads the start and overrides of every [[stage]] table into scene.stages (their scenes are
// left null); `stages` may be null (no table).
template <int D>
void read_stage_tables(Scene<D>& scene, const toml::array* stages, const std::string& path,
                       std::string_view text);

// The overrides stage k's scene is read with: the command line's, then stages 1 … k's.
template <int D>
std::vector<std::string> stage_overrides(const Scene<D>& scene, std::size_t k);

// Throws SceneError ("[[stage]] k: …") when `stage` changes what a stage may not change with
// respect to `base`.
template <int D>
void check_stage(const Scene<D>& base, const Scene<D>& stage, std::size_t k);

// "[[stage]] k: " followed by a message of the reader about stage k's scene, its overrides
// named as the stage's `set` entries.
std::string stage_message(std::size_t k, std::string_view message);

} // namespace grains
