#pragma once
// The two ways a run can end badly, mapped to the command line's exit codes:
//   SceneError  — bad input (scene file, --set override, method settings): exit 1. The message is
//                 one line, "file:line:column: key: what was expected", and is printed as is.
//   RunFailure  — the run itself failed (divergence, solver failure, inelastic collapse): exit 2.
//                 The output file keeps every frame written so far.
#include <stdexcept>
#include <string>

namespace grains {

class SceneError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class RunFailure : public std::runtime_error {
  public:
    // state_valid: the method put the state back to its last good value before throwing, so the
    // driver may write it as a last frame.
    explicit RunFailure(const std::string& what, bool state_valid = false)
        : std::runtime_error(what), state_valid_(state_valid) {}
    bool state_valid() const { return state_valid_; }

  private:
    bool state_valid_;
};

} // namespace grains
