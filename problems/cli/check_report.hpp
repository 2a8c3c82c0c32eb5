#pragma once
// `grains check SCENE`: what the scene describes and the numbers derived from it — grain count
// and masses, the contact law's derived quantities (PHYSICS.md §1), the time step each method
// would use, the regime the scene stands in (problems/cli/regime.hpp) — and every warning,
// without running anything.
#include "core/scene_reader.hpp"

#include <ostream>

namespace grains {

// Prints the report; returns the number of warnings printed.
int print_check_report(const AnyScene& scene, std::ostream& out);

} // namespace grains
