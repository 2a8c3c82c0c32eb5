#pragma once
// Limits on what a scene may ask for, checked before the scene is parsed or run
// (docs/scene-file.md, "Input limits"). Each bounds a resource that would otherwise grow
// without bound with a few bytes of input: the parser's stack (nesting), the run's frames.
#include <cstdint>
#include <string_view>

namespace grains {

// Tables within tables: the parts of a dotted key or table header (`a.b.c` is 3 deep), plus
// the inline tables and arrays a value opens. toml++ parses them recursively, so a header
// [a.a.…] 10⁵ parts deep overflows the stack; no scene needs more than a few levels.
inline constexpr int max_nesting_depth = 64;

// Output instants of a run (frames and series rows): each is a frame in the output file, so
// a run above this is refused before it starts (an interval of 1e-300 would never finish).
inline constexpr double max_output_frames = 1e7;

// Grains a scene may hold once its [[generate]] tables have run: a generator asking for more
// (a count, or a solid fraction of a large region) is refused before it draws them.
inline constexpr double max_scene_grains = 1e7;

// Above this many time steps `grains check` warns that the run may not finish.
inline constexpr double steps_warning = 1e8;

// Throws SceneError "path:line:column: ..." at the first place where `text` nests deeper than
// max_nesting_depth. Strings and comments are skipped; the scan does not otherwise validate
// TOML (the parser does that afterwards).
void check_nesting(std::string_view text, std::string_view path);

} // namespace grains
