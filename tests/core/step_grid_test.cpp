// Fixed steps on the output instants: the step that divides the interval, and the steps of an
// interval shorter than the others.
#include "core/step_grid.hpp"

#include <catch2/catch.hpp>

using namespace grains;

TEST_CASE("a step that divides the output interval is kept bit for bit", "[core][step_grid]") {
    // 1e-3 / 1e-4 is 10 up to one rounding: the step asked for is used as it is.
    const StepChoice c = step_dividing(1e-3, 1e-4);
    CHECK_FALSE(c.adjusted);
    CHECK(c.timestep == 1e-4);
    CHECK(c.steps_per_interval == 10);
    const StepChoice same = step_dividing(0.05, 0.05);
    CHECK_FALSE(same.adjusted);
    CHECK(same.steps_per_interval == 1);
}

TEST_CASE("a step that does not divide the interval is lowered to the next one that does",
          "[core][step_grid]") {
    // 0.05 / 4e-3 = 12.5: thirteen steps of 0.05/13 (the cd case).
    const StepChoice c = step_dividing(0.05, 4e-3);
    CHECK(c.adjusted);
    CHECK(c.steps_per_interval == 13);
    CHECK(c.timestep == 0.05 / 13);
    CHECK(c.timestep < 4e-3);
    // Just above a whole number of steps, the step is lowered by a hair, never raised.
    const StepChoice hair = step_dividing(1.0, 1.0 / 3.0 * (1 - 1e-6));
    CHECK(hair.adjusted);
    CHECK(hair.steps_per_interval == 4);
    // A step longer than the interval: one step of the interval.
    const StepChoice one = step_dividing(0.01, 0.5);
    CHECK(one.adjusted);
    CHECK(one.steps_per_interval == 1);
    CHECK(one.timestep == 0.01);
}

TEST_CASE("steps over an interval land on its end", "[core][step_grid]") {
    const IntervalSteps whole = steps_over(0.05, 0.05 / 13);
    CHECK(whole.count == 13);
    CHECK(whole.timestep == 0.05 / 13);
    // The last interval of a duration of 1.03 with an interval of 0.1: 0.03 in steps of at most
    // 0.01/3 — nine equal steps of 0.03/9.
    const IntervalSteps last = steps_over(0.03, 0.01 / 3);
    CHECK(last.count == 9);
    CHECK(last.timestep * 9 == Approx(0.03).epsilon(1e-15));
    const IntervalSteps shorter = steps_over(0.025, 0.01);
    CHECK(shorter.count == 3);
    CHECK(shorter.timestep == 0.025 / 3);
    CHECK(steps_over(0.0, 0.1).count == 0);
    CHECK(steps_over(-1.0, 0.1).count == 0);
}

TEST_CASE("degenerate ratios keep the step asked for", "[core][step_grid]") {
    // An interval that is not set (a scene built in code) or a ratio beyond any step count.
    CHECK(step_dividing(0.0, 1e-3).timestep == 1e-3);
    CHECK_FALSE(step_dividing(0.0, 1e-3).adjusted);
    CHECK(step_dividing(1.0, 1e-300).timestep == 1e-300);
    CHECK(steps_over(1.0, 1e-300).timestep == 1e-300);
}
