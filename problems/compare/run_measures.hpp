#pragma once
// The observables `grains compare` and the cross-method validation cases tabulate for one run,
// read back from its run file (docs/output.md), so that every method is measured by the same
// code from the same data and none is trusted to measure itself.
//
// From the last series row: kinetic energy, momentum. From the frames:
//   contacts                   m of the last frame;
//   mean_force_per_contact     Σ|F| / m over the contacts of the last frame (0 without contacts);
//   total_contact_force        Σ_c |F_c| at each frame, averaged over the frames after the first:
//                              a time average of the force carried, which compares across methods
//                              whose frames hold different things — md's instantaneous forces,
//                              cd's percussions and ed's impulses over the output interval
//                              divided by its length (all three are rates of momentum
//                              transfer);
//   wall_force                 Σ over grain–wall contacts of F·n (the load on the walls), the
//                              same time average over the frames of the window; wall_forces
//                              the same wall by wall; wall_force_vector the vector sum Σ F
//                              (at rest under gravity, minus the weight of what the walls carry);
//   coordination               z* of the last frame (core/packing_measures.hpp: rattlers removed
//                              with k = 2 with friction, D + 1 without; force-bearing above 10⁻⁶
//                              of the mean |F·n|).
// The window of the time averages is [window_start · t_end, t_end]: 0 for a whole run, 0.5 for
// the settled second half of a pile.
//
// From the series, when the method writes it: the sum of `solver_iterations` over the rows (the
// series names a quantity, not a method: any iterative method may write it).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace grains {

struct RunMeasures {
    std::string method;
    std::string status; // the file's status attribute: completed, failed: …
    int dimension = 0;
    std::size_t grains = 0;
    std::size_t frames = 0;
    double final_time = 0.0;
    double kinetic_energy = 0.0;
    std::vector<double> momentum;                // (D)
    std::vector<std::vector<double>> velocities; // final velocity of each grain (small scenes)
    std::size_t contacts = 0;
    double mean_force_per_contact = 0.0;
    double total_contact_force = 0.0;
    double wall_force = 0.0;
    std::vector<double> wall_forces;       // (walls) the same, wall by wall
    std::vector<double> wall_force_vector; // (D) Σ over grain–wall contacts of F, time average
    double coordination = 0.0;
    double solver_iterations = -1.0; // < 0: the method writes no such series
};

// Measures the run in `file`; velocities are kept when the run has at most `small_scene` grains.
RunMeasures measure_run(const std::filesystem::path& file, std::size_t small_scene = 10,
                        double window_start = 0.0);

} // namespace grains
