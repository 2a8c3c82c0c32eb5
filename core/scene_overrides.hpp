#pragma once
// `--set key=value` overrides of a scene file, applied to the parsed TOML document before the
// scene is read, so that an override passes the same checks as the file and its errors name it
// ("--set law.kn=-1: [law] kn = -1: must be > 0").
//
// Keys are dotted paths: `duration`, `law.kn`, `md.timestep`; array-of-table entries are
// addressed by index, `grain.0.velocity` or `grain[0].velocity`. Values are TOML values
// (`1e5`, `true`, `[1.0, 0.0]`, `"hertz"`); a bare word such as `hertz` is taken as a string.
// Missing tables on the path are created; a key unknown to the scene then fails as a typo would.
#include <toml++/toml.h>

#include <string>

namespace grains {

void apply_override(toml::table& document, const std::string& assignment);

} // namespace grains
