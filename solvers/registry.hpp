#pragma once
// The methods a scene can be run with, by name: what `grains run --method NAME` builds.
#include "core/method.hpp"
#include "core/run_loop.hpp"

#include <memory>
#include <string>
#include <vector>

namespace grains {

// Names of every method, in the order `grains demo` runs them.
std::vector<std::string> method_names();

// One line on what the method is, for help texts.
std::string method_summary(const std::string& name);

// Builds a method for a scene; throws SceneError for an unknown name or a scene the method
// cannot run (with the reason).
template <int D>
std::unique_ptr<Method<D>> make_method(const std::string& name, const Scene<D>& scene);

// Sets options.make_method_2d and _3d to make_method(name, …): what a run of a scene with
// [[stage]] tables builds each stage's method with (core/run_loop.hpp).
void set_stage_methods(RunOptions& options, const std::string& name);

// Why the method cannot run this scene, or an empty string if it can as far as is known before
// running: the SceneError message of a scene the method refuses (make_method), or the method's
// own Method::cannot_run_reason (a limit of its physics). `grains compare` lists the reason in
// place of the run, so that no caller needs to know which method has which limit.
template <int D>
std::string cannot_run(const std::string& name, const Scene<D>& scene);

// The time step the method would use on this scene, as a line for `grains check`.
template <int D>
std::string describe_timestep(const std::string& name, const Scene<D>& scene);

extern template std::unique_ptr<Method<2>> make_method<2>(const std::string&, const Scene<2>&);
extern template std::unique_ptr<Method<3>> make_method<3>(const std::string&, const Scene<3>&);
extern template std::string cannot_run<2>(const std::string&, const Scene<2>&);
extern template std::string cannot_run<3>(const std::string&, const Scene<3>&);
extern template std::string describe_timestep<2>(const std::string&, const Scene<2>&);
extern template std::string describe_timestep<3>(const std::string&, const Scene<3>&);

} // namespace grains
