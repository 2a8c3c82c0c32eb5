#pragma once
// Fixed-step methods (md, cd) on the output instants of the run loop (core/run_loop.hpp).
//
// The run loop asks every method for its state at the same instants t_k = k · output_interval
// (and at the duration), so that `grains compare` compares the same states. A fixed-step method
// lands on each of them: its step divides the output interval (step_dividing), and each advance
// from t_{k−1} to t_k takes a whole number of such steps, or, over a last interval shorter than
// the others, the fewest equal steps no longer than it (steps_over).
#include <cstdint>

namespace grains {

// Relative slack within which a ratio of times counts as a whole number: far above the
// round-off of k · interval (10⁻¹⁶ relative), far below any step a user would choose on purpose.
inline constexpr double step_grid_slack = 1e-9;

struct StepChoice {
    double timestep = 0.0;                // divides the output interval
    std::uint64_t steps_per_interval = 0; // interval / timestep
    bool adjusted = false;                // smaller than the step asked for
};

// The largest step no larger than `wanted` that divides `interval`: `wanted` itself when
// interval / wanted is a whole number (to step_grid_slack), else interval / ⌈interval / wanted⌉.
// interval and wanted are finite and positive.
StepChoice step_dividing(double interval, double wanted);

struct IntervalSteps {
    std::uint64_t count = 0; // steps to take (0 when span ≤ 0)
    double timestep = 0.0;   // their size
};

// The steps that cover `span` with steps of at most `step`: `step` itself when span is a whole
// number of them (to step_grid_slack), else ⌈span / step⌉ equal steps of span / count.
IntervalSteps steps_over(double span, double step);

} // namespace grains
