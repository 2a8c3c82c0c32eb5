#include "solvers/registry.hpp"

#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/step_grid.hpp"
#include "solvers/cd/contact_dynamics.hpp"
#include "solvers/ed/ed_model.hpp"
#include "solvers/ed/event_driven.hpp"
#include "solvers/free/free_flight.hpp"
#include "solvers/md/md_model.hpp"
#include "solvers/md/molecular_dynamics.hpp"

namespace grains {

std::vector<std::string> method_names() {
    return {"free", "md", "cd", "ed"};
}

std::string method_summary(const std::string& name) {
    if (name == "free") {
        return "free flight under gravity, no contacts (exact reference)";
    }
    if (name == "md") {
        return "soft-contact molecular dynamics (linear or Hertz–Mindlin, Coulomb, damping)";
    }
    if (name == "cd") {
        return "Moreau–Jean contact dynamics of rigid grains (nsgs or apgd)";
    }
    if (name == "ed") {
        return "event-driven hard grains (exact flights, Walton's rough collisions, TC model)";
    }
    return "";
}

template <int D>
std::unique_ptr<Method<D>> make_method(const std::string& name, const Scene<D>& scene) {
    if (name == "free") {
        return std::make_unique<FreeFlight<D>>(scene);
    }
    if (name == "md") {
        return std::make_unique<MolecularDynamics<D>>(scene);
    }
    if (name == "cd") {
        return std::make_unique<ContactDynamics<D>>(scene);
    }
    if (name == "ed") {
        return std::make_unique<EventDriven<D>>(scene);
    }
    std::string known;
    for (const std::string& m : method_names()) {
        known += (known.empty() ? "" : ", ") + m;
    }
    throw SceneError("unknown method '" + name + "' (available: " + known + ")");
}

template <int D>
std::string cannot_run(const std::string& name, const Scene<D>& scene) {
    try {
        return make_method<D>(name, scene)->cannot_run_reason();
    } catch (const SceneError& e) {
        return e.what();
    }
}

template <int D>
std::string describe_timestep(const std::string& name, const Scene<D>& scene) {
    (void)scene;
    if (name == "free") {
        return "none: exact trajectories between output instants";
    }
    if (name == "md") {
        return describe_md_timestep<D>(scene);
    }
    if (name == "cd") {
        if (!(scene.cd.timestep > 0.0)) {
            return "cannot run: [cd] timestep is required";
        }
        const StepChoice grid = step_dividing(scene.output_interval, scene.cd.timestep);
        return six_digits(grid.timestep) +
               (grid.adjusted ? " ([cd] timestep " + six_digits(scene.cd.timestep) +
                                    " lowered to divide output_interval)"
                              : std::string(" ([cd] timestep, fixed)")) +
               ", " + std::to_string(grid.steps_per_interval) + " steps an output interval";
    }
    if (name == "ed") {
        return describe_ed_timestep<D>(scene);
    }
    return "unknown method";
}

void set_stage_methods(RunOptions& options, const std::string& name) {
    options.make_method_2d = [name](const Scene<2>& scene) { return make_method<2>(name, scene); };
    options.make_method_3d = [name](const Scene<3>& scene) { return make_method<3>(name, scene); };
}

template std::unique_ptr<Method<2>> make_method<2>(const std::string&, const Scene<2>&);
template std::unique_ptr<Method<3>> make_method<3>(const std::string&, const Scene<3>&);
template std::string cannot_run<2>(const std::string&, const Scene<2>&);
template std::string cannot_run<3>(const std::string&, const Scene<3>&);
template std::string describe_timestep<2>(const std::string&, const Scene<2>&);
template std::string describe_timestep<3>(const std::string&, const Scene<3>&);

} // namespace grains
