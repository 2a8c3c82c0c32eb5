#include "core/scene_stages.hpp"

#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/toml_fields.hpp"

#include <cmath>

namespace grains {

namespace {

// The keys of a stage's scene that must stay those of the run (the header): a stage that sets
// one is refused at once, naming it.
bool fixed_for_the_run(const std::string& assignment) {
    const std::size_t end = assignment.find_first_of(".[=");
    const std::string first = assignment.substr(0, end);
    for (const char* key :
         {"dimension", "duration", "output_interval", "from", "from_frame", "stage", "measure"}) {
        if (first == key) {
            return true;
        }
    }
    return false;
}

} // namespace

std::string stage_message(std::size_t k, std::string_view message) {
    std::string m(message);
    for (std::size_t at = m.find("--set "); at != std::string::npos; at = m.find("--set ", at)) {
        m.replace(at, 6, "set ");
    }
    return "[[stage]] " + std::to_string(k) + ": " + m;
}

template <int D>
void read_stage_tables(Scene<D>& scene, const toml::array* stages, const std::string& path,
                       std::string_view text) {
    if (stages == nullptr) {
        return;
    }
    const double interval = scene.output_interval;
    double previous = 0.0;
    for (std::size_t s = 0; s < stages->size(); ++s) {
        const std::size_t k = s + 1;
        TomlFields f(*stages->get(s)->as_table(), "[[stage]] " + std::to_string(k), path, text);
        SceneStage<D> stage;
        stage.start = f.number("start", Range::positive());
        stage.set = f.strings("set");
        f.finish();
        if (!(stage.start < scene.duration)) {
            f.fail("start", "must be before duration = " + six_digits(scene.duration) +
                                " (duration is the total simulated time of all stages)");
        }
        if (!(stage.start > previous)) {
            f.fail("start",
                   "must be after the start of the stage before (" + six_digits(previous) + ")");
        }
        // On the output grid: each start is a frame, and md's and cd's step grids, which end on
        // every output instant, stay those of an unstaged run.
        const double n = std::round(stage.start / interval);
        const double t = output_instant(static_cast<std::size_t>(n), scene.duration, interval);
        if (std::abs(t - stage.start) > 1e-9 * interval) {
            const double below = std::floor(stage.start / interval) * interval;
            f.fail("start", "must be an output instant k · output_interval (output_interval = " +
                                six_digits(interval) + "): the nearest are " + six_digits(below) +
                                " and " + six_digits(below + interval));
        }
        stage.start = t;
        stage.instant = static_cast<std::size_t>(n);
        for (const std::string& assignment : stage.set) {
            if (fixed_for_the_run(assignment)) {
                f.fail("set", "\"" + assignment +
                                  "\": a stage cannot change dimension, duration, "
                                  "output_interval, from, from_frame, [measure] or the stages");
            }
        }
        previous = stage.start;
        scene.stages.push_back(std::move(stage));
    }
}

template <int D>
std::vector<std::string> stage_overrides(const Scene<D>& scene, std::size_t k) {
    std::vector<std::string> overrides = scene.overrides;
    for (std::size_t s = 0; s < k && s < scene.stages.size(); ++s) {
        overrides.insert(overrides.end(), scene.stages[s].set.begin(), scene.stages[s].set.end());
    }
    return overrides;
}

template <int D>
void check_stage(const Scene<D>& base, const Scene<D>& stage, std::size_t k) {
    const auto refuse = [&](const std::string& what) {
        throw SceneError("[[stage]] " + std::to_string(k) + ": " + what +
                         " (a stage changes how the run goes on, not what it holds)");
    };
    const auto count = [&](const std::string& what, std::size_t here, std::size_t there) {
        if (here != there) {
            refuse("the scene has " + std::to_string(here) + " " + what + ", the stage " +
                   std::to_string(there));
        }
    };
    count("grains", base.grain_count(), stage.grain_count());
    count("walls", base.wall_count(), stage.wall_count());
    count("rigid bodies", base.rigid_body_count(), stage.rigid_body_count());
    for (std::size_t i = 0; i < base.grain_count(); ++i) {
        const bool same = base.grains.diameter[i] == stage.grains.diameter[i] &&
                          base.grains.mass[i] == stage.grains.mass[i] &&
                          base.grains.fixed[i] == stage.grains.fixed[i] &&
                          (base.grains.body.empty() || base.grains.body[i] == stage.grains.body[i]);
        if (!same) {
            refuse("grain " + std::to_string(i) +
                   " changes its diameter, mass, `fixed` or rigid body");
        }
    }
    for (std::size_t w = 0; w < base.wall_count(); ++w) {
        if (base.walls[w].point != stage.walls[w].point ||
            base.walls[w].normal != stage.walls[w].normal) {
            refuse("wall " + std::to_string(w) +
                   " changes its point or normal (its motion is the state's)");
        }
    }
    for (std::size_t w = 0; w < base.wall_count(); ++w) {
        if (base.walls[w].load_controlled() != stage.walls[w].load_controlled()) {
            refuse("wall " + std::to_string(w) + " changes from " +
                   (base.walls[w].load_controlled() ? "a load (pressure > 0) to imposed motion"
                                                    : "imposed motion to a load (pressure > 0)") +
                   ": a wall keeps its control in every stage");
        }
    }
    for (std::size_t b = 0; b < base.rigid_body_count(); ++b) {
        if (base.bodies[b].control != stage.bodies[b].control) {
            refuse("rigid body " + std::to_string(b) +
                   " changes the control of an axis: a body keeps its controls in every stage");
        }
    }
    for (int a = 0; a < D; ++a) {
        const bool here = base.box.defined && base.box.periodic[a];
        const bool there = stage.box.defined && stage.box.periodic[a];
        if (here != there) {
            refuse("axis " + std::to_string(a) + " is " + (here ? "" : "not ") +
                   "periodic in the scene, " + (there ? "" : "not ") + "periodic in the stage");
        }
    }
}

template void read_stage_tables<2>(Scene<2>&, const toml::array*, const std::string&,
                                   std::string_view);
template void read_stage_tables<3>(Scene<3>&, const toml::array*, const std::string&,
                                   std::string_view);
template std::vector<std::string> stage_overrides<2>(const Scene<2>&, std::size_t);
template std::vector<std::string> stage_overrides<3>(const Scene<3>&, std::size_t);
template void check_stage<2>(const Scene<2>&, const Scene<2>&, std::size_t);
template void check_stage<3>(const Scene<3>&, const Scene<3>&, std::size_t);

} // namespace grains
