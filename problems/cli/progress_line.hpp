#pragma once
// The progress line of long runs: on stderr, only when stderr is a terminal, only once the run
// has lasted a second, refreshed at most four times a second, erased at the end. The methods
// report at least every 0.1 s or so (Method::tick_progress), so the line appears after the
// first second however slow the steps.
//
//   [md] t = 0.0123 / 0.05 (24.6 %)  elapsed 3.2 s  remaining 9.8 s
#include <chrono>
#include <string>

namespace grains {

class ProgressLine {
  public:
    ProgressLine(std::string method, double duration, bool enabled);
    ~ProgressLine();
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;

    void update(double time);
    void finish(); // erases the line if one was printed

  private:
    using Clock = std::chrono::steady_clock;
    std::string method_;
    double duration_;
    bool enabled_;
    bool shown_ = false;
    Clock::time_point start_;
    Clock::time_point last_;
};

} // namespace grains
