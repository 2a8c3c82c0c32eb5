#include "problems/cli/interrupt.hpp"

#include <csignal>

namespace grains {

namespace {

// Lock-free, so that storing from a signal handler is async-signal-safe.
static_assert(std::atomic<int>::is_always_lock_free);
std::atomic<int> interrupt_signal{0};

extern "C" void on_interrupt(int signal) {
    int none = 0;
    if (!interrupt_signal.compare_exchange_strong(none, signal)) {
        // The second signal: the user does not want to wait for the frame being finished.
        std::signal(signal, SIG_DFL);
        std::raise(signal);
    }
}

} // namespace

const std::atomic<int>& install_interrupt_handlers() {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    // Restarted system calls: a write of the run file interrupted by the signal goes on rather
    // than failing with EINTR.
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    return interrupt_signal;
}

} // namespace grains
