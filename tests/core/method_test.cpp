// What every method inherits from Method<D>: the progress reports of stepping methods.
#include "core/method.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <thread>
#include <vector>

using namespace grains;

namespace {

// Steps of a chosen wall-clock cost, each followed by tick_progress as md and cd do.
class SlowSteps final : public Method<2> {
  public:
    explicit SlowSteps(std::chrono::microseconds cost) : cost_(cost) {}
    std::string name() const override { return "slow"; }
    void advance(State<2>& state, double until) override {
        for (int k = 0; k < 400; ++k) {
            std::this_thread::sleep_for(cost_);
            state.time = until * (k + 1) / 400.0;
            this->tick_progress(state.time);
        }
    }

  private:
    std::chrono::microseconds cost_;
};

using Seconds = std::chrono::duration<double>;

std::vector<double> report_times(std::chrono::microseconds cost) {
    SlowSteps method(cost);
    const auto start = std::chrono::steady_clock::now();
    std::vector<double> at;
    method.set_progress(
        [&](double) { at.push_back(Seconds(std::chrono::steady_clock::now() - start).count()); });
    State<2> state;
    method.advance(state, 1.0);
    return at;
}

} // namespace

TEST_CASE("progress is reported within a fraction of a second however slow the steps",
          "[core][method]") {
    // 10 ms steps: a report every 512 steps (md's former rule) came after 5 s.
    const std::vector<double> slow = report_times(std::chrono::microseconds(10000));
    REQUIRE_FALSE(slow.empty());
    CHECK(slow.front() < 0.5);
    for (std::size_t k = 1; k < slow.size(); ++k) {
        CHECK(slow[k] - slow[k - 1] < 0.5); // the stride halves when reports come slowly
    }
    // Fast steps: few reports, the stride grows (the clock is not read every step).
    const std::vector<double> fast = report_times(std::chrono::microseconds(1));
    CHECK(fast.size() < 40);
}
