#include "problems/cli/progress_line.hpp"

#include <cstdio>
#include <unistd.h>

namespace grains {

ProgressLine::ProgressLine(std::string method, double duration, bool enabled)
    : method_(std::move(method)), duration_(duration),
      enabled_(enabled && isatty(STDERR_FILENO) == 1), start_(Clock::now()), last_(start_) {}

ProgressLine::~ProgressLine() {
    finish();
}

void ProgressLine::update(double time) {
    if (!enabled_) {
        return;
    }
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 1.0 || std::chrono::duration<double>(now - last_).count() < 0.25) {
        return;
    }
    last_ = now;
    const double fraction = duration_ > 0 ? time / duration_ : 0.0;
    const double remaining = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    // %.3g: a run that cannot finish (a step of 1e-150) has a remaining time of 10¹⁴⁰ s,
    // which %.1f would print with 140 digits.
    std::fprintf(stderr, "\r[%s] t = %.6g / %.6g (%.3g %%)  elapsed %.1f s  remaining %.3g s\033[K",
                 method_.c_str(), time, duration_, 100.0 * fraction, elapsed, remaining);
    std::fflush(stderr);
    shown_ = true;
}

void ProgressLine::finish() {
    if (shown_) {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
        shown_ = false;
    }
}

} // namespace grains
