#include "core/step_grid.hpp"

#include <algorithm>
#include <cmath>

namespace grains {

namespace {

// Counts at and above this are left to the step asked for (a double that large has no unit
// digit, and the count must fit a std::uint64_t).
constexpr double most_steps = 0x1p62;

// ⌈ratio⌉, except that a ratio within step_grid_slack of a whole number counts as it.
double whole_steps(double ratio) {
    const double nearest = std::round(ratio);
    if (nearest >= 1.0 && std::abs(ratio - nearest) <= step_grid_slack * nearest) {
        return nearest;
    }
    return std::max(1.0, std::ceil(ratio));
}

} // namespace

StepChoice step_dividing(double interval, double wanted) {
    StepChoice c;
    const double ratio = interval / wanted;
    if (!(ratio < most_steps) || !(interval > 0.0)) { // a NaN fails the first test
        c.timestep = wanted;
        return c;
    }
    const double n = whole_steps(ratio);
    c.steps_per_interval = static_cast<std::uint64_t>(n);
    c.adjusted = std::abs(ratio - n) > step_grid_slack * n;
    c.timestep = c.adjusted ? interval / n : wanted;
    return c;
}

IntervalSteps steps_over(double span, double step) {
    IntervalSteps s;
    if (!(span > 0.0)) {
        return s;
    }
    const double ratio = span / step;
    if (!(ratio < most_steps)) {
        s.count = static_cast<std::uint64_t>(most_steps);
        s.timestep = step;
        return s;
    }
    const double n = whole_steps(ratio);
    s.count = static_cast<std::uint64_t>(n);
    s.timestep = std::abs(ratio - n) <= step_grid_slack * n ? step : span / n;
    return s;
}

} // namespace grains
