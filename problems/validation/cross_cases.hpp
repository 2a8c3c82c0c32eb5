#pragma once
// The cross-method validation cases (validation/cross/README.md), for the registry of
// problems/validation/validation_case.hpp, and what their implementations share: loading a
// case's scene file, running a method on it to a run file in the scratch directory, and reading
// a series back.
#include "core/run_loop.hpp"
#include "core/scene_reader.hpp"
#include "problems/validation/validation_case.hpp"

#include <string>
#include <vector>

namespace grains {

// The five cases: binary collision, cooling gas, settled pile, incline, Newton's cradle.
std::vector<ValidationCase> cross_cases();

ValidationOutcome cross_binary_collision(const ValidationContext& context);
ValidationOutcome cross_cooling_gas(const ValidationContext& context);
ValidationOutcome cross_settled_pile(const ValidationContext& context);
ValidationOutcome cross_incline(const ValidationContext& context);
ValidationOutcome cross_newton_cradle(const ValidationContext& context);

namespace cross_case {

// validation/cross/<file> with overrides; throws SceneError if its dimension is not D.
template <int D>
Scene<D> load(const ValidationContext& context, const std::string& file,
              const std::vector<std::string>& overrides = {});

template <int D>
struct MethodRun {
    RunSummary summary;
    State<D> state;             // at the end
    std::filesystem::path file; // the run file
};

// Runs `method` on the scene to <scratch>/<tag>-<method>.h5.
template <int D>
MethodRun<D> run(const Scene<D>& scene, const std::string& method, const ValidationContext& context,
                 const std::string& tag);

// One series of a run file (the common length), "time" included.
std::vector<double> series(const std::filesystem::path& file, const std::string& name);

// Least-squares slope of y against x over the points with x in [x0, x1].
double slope(const std::vector<double>& x, const std::vector<double>& y, double x0, double x1);

extern template Scene<2> load<2>(const ValidationContext&, const std::string&,
                                 const std::vector<std::string>&);
extern template Scene<3> load<3>(const ValidationContext&, const std::string&,
                                 const std::vector<std::string>&);
extern template MethodRun<2> run<2>(const Scene<2>&, const std::string&, const ValidationContext&,
                                    const std::string&);
extern template MethodRun<3> run<3>(const Scene<3>&, const std::string&, const ValidationContext&,
                                    const std::string&);

} // namespace cross_case

} // namespace grains
