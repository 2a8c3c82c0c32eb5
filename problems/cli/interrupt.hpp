#pragma once
// SIGINT and SIGTERM during a run: the handler only records the signal in an atomic flag; the
// run loop and the methods read it (RunOptions::stop, Method::set_stop), finish the frame being
// written, write the state they stopped at as a last frame, mark the file "interrupted", and
// the command exits with 128 + the signal (130, 143). A second signal of either kind, while
// the first is being honoured, ends the process at once with the default action (the file
// still keeps every committed frame, docs/output.md "Durability").
#include <atomic>

namespace grains {

// Installs the handlers (idempotent). Returns the flag: 0 while no signal came, else the
// signal's number.
const std::atomic<int>& install_interrupt_handlers();

} // namespace grains
