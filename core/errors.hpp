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
    using std::runtime_error::runtime_error;
};

} // namespace grains
