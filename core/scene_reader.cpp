#include "core/scene_reader.hpp"

#include "core/errors.hpp"
#include "core/scene_generators.hpp"
#include "core/scene_limits.hpp"
#include "core/scene_overrides.hpp"
#include "core/scene_stages.hpp"
#include "core/toml_fields.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>

namespace grains {

namespace {

const char* axis_name(int a) {
    return a == 0 ? "x" : a == 1 ? "y" : "z";
}

// A top-level table or array of tables, type-checked.
const toml::table* sub_table(TomlFields& top, std::string_view key) {
    const toml::node* node = top.raw(key);
    if (node == nullptr) {
        return nullptr;
    }
    if (!node->is_table()) {
        top.fail(key, "expected a table [" + std::string(key) + "]");
    }
    return node->as_table();
}

template <int D>
Spin<D> read_spin(TomlFields& f, std::string_view key) {
    if constexpr (D == 2) {
        return f.number(key, Range::any(), 0.0);
    } else {
        return f.vector<3>(key, Vec<3>::Zero());
    }
}

template <int D>
Orientation<D> read_orientation(TomlFields& f, std::string_view key) {
    if constexpr (D == 2) {
        return f.number(key, Range::any(), 0.0);
    } else {
        const std::vector<double> q = f.numbers(key, 4, std::vector<double>{1.0, 0.0, 0.0, 0.0});
        // Scaled by its largest component before normalising: the squares of [1e308, 1e308, 0, 0]
        // overflow and those of [1e-320, 0, 0, 0] underflow, though both are rotations.
        const double largest =
            std::max({std::abs(q[0]), std::abs(q[1]), std::abs(q[2]), std::abs(q[3])});
        if (!(largest > 0.0)) {
            f.fail(key, "a quaternion [w, x, y, z] must be nonzero");
        }
        const Eigen::Quaterniond quaternion(q[0] / largest, q[1] / largest, q[2] / largest,
                                            q[3] / largest); // w, x, y, z
        return quaternion.normalized();
    }
}

LawParameters read_law(const toml::table* table, const std::string& path, std::string_view text,
                       int dimension) {
    LawParameters law;
    if (table == nullptr) {
        return law;
    }
    TomlFields f(*table, "[law]", path, text);
    const std::string normal = f.choice("normal", {"linear", "hertz"}, std::string("linear"));
    law.normal = normal == "hertz" ? NormalLaw::hertz : NormalLaw::linear;
    // Parameters of the other normal law are refused rather than ignored: a scene that sets
    // youngs_modulus with the linear law almost certainly meant something else.
    const bool linear = law.normal == NormalLaw::linear;
    for (const char* key : {"kn", "kt"}) {
        if (!linear && f.has(key)) {
            f.fail(key,
                   "is a parameter of normal = \"linear\" (this scene has normal = \"hertz\")");
        }
    }
    for (const char* key : {"youngs_modulus", "poisson_ratio"}) {
        if (linear && f.has(key)) {
            f.fail(key,
                   "is a parameter of normal = \"hertz\" (this scene has normal = \"linear\")");
        }
    }
    law.kn = f.number("kn", Range::positive(), 0.0);
    law.kt = f.number("kt", Range::non_negative(), -1.0);
    law.youngs_modulus = f.number("youngs_modulus", Range::positive(), 0.0);
    law.poisson_ratio = f.number("poisson_ratio", Range::open(0.0, 0.5), 0.3);
    law.friction = f.number("friction", Range::non_negative(), 0.0);
    law.restitution = f.number("restitution", Range::closed(0.0, 1.0), 1.0);
    law.tangential_restitution = f.number("tangential_restitution", Range::closed(-1.0, 1.0), 0.0);
    law.cohesion = f.number("cohesion", Range::non_negative(), 0.0);
    law.cohesion_force = f.number("cohesion_force", Range::non_negative(), 0.0);
    law.cohesion_range = f.number("cohesion_range", Range::non_negative(), 0.0);
    if ((law.cohesion_force > 0.0) != (law.cohesion_range > 0.0)) {
        f.fail(law.cohesion_force > 0.0 ? "cohesion_force" : "cohesion_range",
               "cohesion_force (F_0) and cohesion_range (D_0) go together");
    }
    if (law.cohesion > 0.0 && dimension == 3) {
        f.fail("cohesion", "the cohesion model F = −γ √(d h) is a model of disks (dimension 2)");
    }
    f.finish();
    return law;
}

// `lower` and `upper` of a [box] or a [cell].
template <int D>
void read_faces(TomlFields& f, Box<D>& box) {
    box.defined = true;
    box.lower = f.vector<D>("lower");
    box.upper = f.vector<D>("upper");
    for (int a = 0; a < D; ++a) {
        if (!(box.upper[a] > box.lower[a])) {
            f.fail("upper",
                   std::string("must exceed lower on every axis (axis ") + axis_name(a) + ")");
        }
    }
}

template <int D>
Box<D> read_box(const toml::table* table, const std::string& path, std::string_view text) {
    Box<D> box;
    if (table == nullptr) {
        return box;
    }
    TomlFields f(*table, "[box]", path, text);
    read_faces<D>(f, box);
    if (f.has("shear_rate")) {
        f.raw("shear_rate");
        f.fail("shear_rate", "Lees–Edwards shear needs a periodic cell on every axis: write it in "
                             "a [cell] table in place of [box]");
    }
    const std::vector<bool> periodic = f.booleans("periodic", D, std::vector<bool>(D, false));
    for (int a = 0; a < D; ++a) {
        box.periodic[a] = periodic[a];
    }
    f.finish();
    return box;
}

// A load-controlled wall: pressure P > 0 with its response (servo_gain or mass). Its area is
// the product of the periodic lengths across it, so its normal lies along an axis and every
// other axis is periodic. The normal part of `velocity` is the initial velocity of a massive
// wall; a servo sets it (it must be 0).
template <int D>
void read_wall_load(TomlFields& f, const Box<D>& box, Wall<D>& wall) {
    const bool servo = f.has("servo_gain"), massive = f.has("mass");
    if (!f.has("pressure")) {
        for (const char* key : {"servo_gain", "mass"}) {
            if (f.has(key)) {
                f.fail(key, "goes with pressure (a load-controlled wall)");
            }
        }
        return;
    }
    wall.pressure = f.number("pressure", Range::positive());
    if (servo == massive) {
        f.fail("pressure", "a load-controlled wall needs one of servo_gain (the servo "
                           "v = (P A − N)/g_p) and mass (M dv/dt = P A − N)");
    }
    wall.servo_gain = f.number("servo_gain", Range::positive(), 0.0);
    wall.mass = f.number("mass", Range::positive(), 0.0);
    int axis = -1;
    for (int a = 0; a < D; ++a) {
        if (std::abs(std::abs(wall.normal[a]) - 1.0) < 1e-12) {
            axis = a;
        }
    }
    if (axis < 0) {
        f.fail("pressure", "a load-controlled wall needs a normal along an axis (its area is "
                           "the periodic cross-section of the box)");
    }
    wall.area = 1.0;
    for (int a = 0; a < D; ++a) {
        if (a == axis) {
            continue;
        }
        if (!box.defined || !box.periodic[a]) {
            f.fail("pressure", std::string("a load-controlled wall needs the axes across it "
                                           "periodic, for its area (axis ") +
                                   axis_name(a) + " is not)");
        }
        wall.area *= box.upper[a] - box.lower[a];
    }
    if (servo && wall.velocity.dot(wall.normal) != 0.0) {
        f.fail("velocity", "the servo sets the normal velocity of a load-controlled wall: its "
                           "normal component must be 0");
    }
}

// [cell]: a periodic cell on every axis, driven per axis (core/cell.hpp).
template <int D>
void read_cell(Scene<D>& scene, const toml::table* table, const std::string& path,
               std::string_view text) {
    TomlFields f(*table, "[cell]", path, text);
    Box<D>& box = scene.box;
    read_faces<D>(f, box);
    for (int a = 0; a < D; ++a) {
        box.periodic[a] = true;
    }
    CellDrive<D>& cell = scene.cell;
    cell.defined = true;
    if (const toml::node* node = f.raw("control")) {
        const toml::array* list = node->as_array();
        if (list == nullptr || list->size() != static_cast<std::size_t>(D)) {
            f.fail("control", "expected " + std::to_string(D) +
                                  " words, one an axis: \"strain_rate\" or \"stress\"");
        }
        for (int a = 0; a < D; ++a) {
            const auto word = list->get(static_cast<std::size_t>(a))->value<std::string>();
            if (!word || (*word != "strain_rate" && *word != "stress")) {
                f.fail("control", std::string("axis ") + axis_name(a) +
                                      ": expected \"strain_rate\" or \"stress\"");
            }
            cell.control[a] = *word == "stress" ? CellControl::stress : CellControl::strain_rate;
        }
    }
    cell.strain_rate = f.vector<D>("strain_rate", Vec<D>::Zero());
    cell.stress = f.vector<D>("stress", Vec<D>::Zero());
    cell.shear_rate = f.number("shear_rate", Range::any(), 0.0);
    cell.stress_viscosity = f.number("stress_viscosity", Range::positive(), 0.0);
    cell.max_strain_rate = f.number("max_strain_rate", Range::positive(), 0.0);
    cell.initial_mean_flow = f.boolean("initial_mean_flow", false);
    for (int a = 0; a < D; ++a) {
        const bool stress = cell.control[a] == CellControl::stress;
        if (stress && cell.strain_rate[a] != 0.0) {
            f.fail("strain_rate", std::string("axis ") + axis_name(a) +
                                      " is a stress axis (control): its rate follows the stress");
        }
        if (!stress && cell.stress[a] != 0.0) {
            f.fail("stress", std::string("axis ") + axis_name(a) +
                                 " is a strain-rate axis (control): give its stress 0");
        }
    }
    if (cell.any_stress_axis() && !(cell.stress_viscosity > 0.0)) {
        f.fail("control", "stress axes need stress_viscosity > 0 (η of ε̇ = (σ − σ*)/η)");
    }
    if (!cell.any_stress_axis()) {
        for (const char* key : {"stress_viscosity", "max_strain_rate"}) {
            if (f.has(key)) {
                f.fail(key, "applies to stress axes: this cell has none (control)");
            }
        }
    }
    f.finish();
}

template <int D>
void read_walls(Scene<D>& scene, const toml::array* walls, const std::string& path,
                std::string_view text) {
    const NormalLaw law = scene.law.normal;
    if (walls == nullptr) {
        return;
    }
    for (std::size_t w = 0; w < walls->size(); ++w) {
        TomlFields f(*walls->get(w)->as_table(), "[[wall]] " + std::to_string(w), path, text);
        Wall<D> wall;
        wall.point = f.vector<D>("point");
        const Vec<D> normal = f.vector<D>("normal");
        if (!(normal.norm() > 0.0)) {
            f.fail("normal", "must be a nonzero vector");
        }
        wall.normal = normal.normalized();
        wall.velocity = f.vector<D>("velocity", Vec<D>::Zero());
        if (law == NormalLaw::linear) {
            for (const char* key : {"youngs_modulus", "poisson_ratio"}) {
                if (f.has(key)) {
                    f.fail(key, "is a parameter of the Hertz law (this scene has normal = "
                                "\"linear\")");
                }
            }
        }
        // inf (TOML's literal) is allowed: a rigid wall.
        wall.youngs_modulus = f.number("youngs_modulus", Range::positive_or_infinite(), 0.0);
        wall.poisson_ratio = f.number("poisson_ratio", Range::open(0.0, 0.5), -1.0);
        for (int a = 0; a < D; ++a) {
            if (scene.box.periodic[a] && std::abs(wall.normal[a]) > 1e-12) {
                f.fail("normal", std::string("a wall cannot cut the periodic axis ") +
                                     axis_name(a) + ": its normal must have no " + axis_name(a) +
                                     " component");
            }
        }
        read_wall_load(f, scene.box, wall);
        f.finish();
        scene.walls.push_back(wall);
        scene.initial.wall_point.push_back(wall.point);
    }
}

// `control = ["velocity", "force", …]`: one word an axis.
template <int D>
std::array<AxisControl, D> read_controls(TomlFields& f) {
    std::array<AxisControl, D> control{};
    const toml::node* node = f.raw("control");
    if (node == nullptr) {
        return control;
    }
    const toml::array* list = node->as_array();
    if (list == nullptr || list->size() != static_cast<std::size_t>(D)) {
        f.fail("control",
               "expected " + std::to_string(D) + " words, one an axis: \"velocity\" or \"force\"");
    }
    for (int a = 0; a < D; ++a) {
        const auto word = list->get(static_cast<std::size_t>(a))->value<std::string>();
        if (!word || (*word != "velocity" && *word != "force")) {
            f.fail("control",
                   std::string("axis ") + axis_name(a) + ": expected \"velocity\" or \"force\"");
        }
        control[a] = *word == "force" ? AxisControl::force : AxisControl::velocity;
    }
    return control;
}

// `velocity_schedule = [[t, vx, vy], …]`: a piecewise-linear imposed velocity from t = 0.
template <int D>
void read_schedule(TomlFields& f, VelocityProgram<D>& program) {
    const toml::node* node = f.raw("velocity_schedule");
    if (node == nullptr) {
        return;
    }
    const toml::array* rows = node->as_array();
    if (rows == nullptr || rows->empty()) {
        f.fail("velocity_schedule", "expected a list of [t, velocity…] rows");
    }
    for (std::size_t k = 0; k < rows->size(); ++k) {
        const toml::array* row = rows->get(k)->as_array();
        const std::string which = "row " + std::to_string(k) + ": ";
        if (row == nullptr || row->size() != static_cast<std::size_t>(D + 1)) {
            f.fail("velocity_schedule",
                   which + "expected [t, " + (D == 2 ? "vx, vy" : "vx, vy, vz") + "]");
        }
        double values[D + 1];
        for (int c = 0; c <= D; ++c) {
            const auto x = row->get(static_cast<std::size_t>(c))->value<double>();
            if (!x || !std::isfinite(*x)) {
                f.fail("velocity_schedule", which + "expected finite numbers");
            }
            values[c] = *x;
        }
        if (k == 0 && values[0] != 0.0) {
            f.fail("velocity_schedule", "the first row is at t = 0");
        }
        if (k > 0 && !(values[0] > program.time.back())) {
            f.fail("velocity_schedule", which + "times must increase");
        }
        program.time.push_back(values[0]);
        program.value.push_back(Eigen::Map<const Vec<D>>(values + 1));
    }
}

} // namespace

template <int D>
Body<D> read_body_drive(TomlFields& f) {
    Body<D> body;
    body.control = read_controls<D>(f);
    body.velocity.constant = f.vector<D>("velocity", Vec<D>::Zero());
    body.force = f.vector<D>("force", Vec<D>::Zero());
    read_schedule<D>(f, body.velocity);
    if (f.has("velocity_schedule") && f.has("velocity")) {
        f.fail("velocity_schedule", "replaces velocity: give one of them");
    }
    body.servo_gain = f.number("servo_gain", Range::non_negative(), 0.0);
    body.mass = f.number("mass", Range::non_negative(), 0.0);
    if (body.any_force_axis()) {
        if ((body.servo_gain > 0.0) == (body.mass > 0.0)) {
            f.fail(f.has("servo_gain") ? "servo_gain" : "control",
                   "force axes need exactly one of servo_gain > 0 (the servo v = (F + "
                   "F_grains)/g_p) and mass > 0 (M dv/dt = F + F_grains)");
        }
        if (body.velocity.scheduled()) {
            f.fail("velocity_schedule", "needs every axis under velocity control");
        }
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::force && body.servo_gain > 0.0 &&
                body.velocity.constant[a] != 0.0) {
                f.fail("velocity", std::string("the servo sets the velocity of force axis ") +
                                       axis_name(a) + ": it must be 0 there");
            }
        }
    } else {
        for (const char* key : {"force", "servo_gain", "mass"}) {
            if (f.has(key)) {
                f.fail(key, "applies to force axes: this body has none (control)");
            }
        }
    }
    return body;
}

template Body<2> read_body_drive<2>(TomlFields&);
template Body<3> read_body_drive<3>(TomlFields&);

namespace {

template <int D>
void read_bodies(Scene<D>& scene, const toml::array* bodies, const std::string& path,
                 std::string_view text) {
    if (bodies == nullptr) {
        return;
    }
    for (std::size_t b = 0; b < bodies->size(); ++b) {
        TomlFields f(*bodies->get(b)->as_table(), "[[body]] " + std::to_string(b), path, text);
        const Body<D> body = read_body_drive<D>(f);
        f.finish();
        scene.bodies.push_back(body);
    }
}

// Every method divides by masses and moments of inertia, and md's step derives from them: a
// diameter or density in range may still give 0 (underflow) or ∞. The key blamed is the one
// that does it: the density if it alone (at unit diameter) gives no finite mass.
template <int D>
void check_mass(TomlFields& f, double diameter, double density) {
    const double m = grain_mass<D>(diameter, density);
    const double inertia = grain_inertia<D>(m, diameter);
    const auto usable = [](double x) { return x > 0.0 && std::isfinite(x); };
    if (usable(m) && usable(inertia)) {
        return;
    }
    const double unit = grain_mass<D>(1.0, density);
    const bool density_alone = !usable(unit) || !usable(grain_inertia<D>(unit, 1.0));
    std::ostringstream why;
    why << "with " << (density_alone ? "diameter " : "density ")
        << (density_alone ? diameter : density) << " gives a mass of " << m
        << " and a moment of inertia of " << inertia << ": both must be finite and > 0";
    f.fail(density_alone ? "density" : "diameter", why.str());
}

// Every run reports the kinetic energy and checks that it is finite at every output instant: a
// velocity or spin whose ½ m |v|² or ½ I |ω|² overflows would fail a run at t = 0 without a
// frame. It is an input error, blamed on its key.
template <int D>
void check_kinetic_energy(TomlFields& f, double diameter, double density, const Vec<D>& velocity,
                          const Spin<D>& spin) {
    const double m = grain_mass<D>(diameter, density);
    const double inertia = grain_inertia<D>(m, diameter);
    const double translation = 0.5 * m * velocity.squaredNorm();
    const double rotation = 0.5 * inertia * squared_norm(spin);
    for (const auto& [key, energy, scale] : {std::tuple{"velocity", translation, m},
                                             std::tuple{"angular_velocity", rotation, inertia}}) {
        if (!std::isfinite(energy)) {
            std::ostringstream why;
            why << "gives a kinetic energy of " << energy << ": |" << key
                << "| must stay below √(2 · 1.8e308 / " << (key[0] == 'v' ? "m" : "I")
                << ") = " << std::sqrt(2.0 / scale) * std::sqrt(std::numeric_limits<double>::max());
            f.fail(key, why.str());
        }
    }
}

template <int D>
void read_grains(Scene<D>& scene, const toml::array* grains, const std::string& path,
                 std::string_view text) {
    if (grains == nullptr) {
        return;
    }
    const Box<D>& box = scene.box;
    for (std::size_t i = 0; i < grains->size(); ++i) {
        TomlFields f(*grains->get(i)->as_table(), "[[grain]] " + std::to_string(i), path, text);
        const Vec<D> position = f.vector<D>("position");
        const Vec<D> velocity = f.vector<D>("velocity", Vec<D>::Zero());
        const Spin<D> spin = read_spin<D>(f, "angular_velocity");
        const Orientation<D> orientation = read_orientation<D>(f, "orientation");
        const double diameter = f.number("diameter", Range::positive());
        const double density = f.number("density", Range::positive());
        const bool fixed = f.boolean("fixed", false);
        if (f.has("body") && scene.bodies.empty()) {
            f.raw("body");
            f.fail("body", "names a rigid body, but the scene has no [[body]]");
        }
        const std::int64_t body =
            f.integer("body", 0, static_cast<std::int64_t>(scene.bodies.size()) - 1, -1);
        if (fixed && body >= 0) {
            f.fail("fixed", "a grain of a body moves with it: it cannot also be fixed");
        }
        check_mass<D>(f, diameter, density);
        check_kinetic_energy<D>(f, diameter, density, velocity, spin);
        for (int a = 0; a < D; ++a) {
            if (box.periodic[a] && !(position[a] >= box.lower[a] && position[a] < box.upper[a])) {
                std::ostringstream why;
                why << "must lie in the periodic box on axis " << axis_name(a) << ": ["
                    << box.lower[a] << ", " << box.upper[a] << ")";
                f.fail("position", why.str());
            }
        }
        f.finish();
        add_grain<D>(scene, position, velocity, diameter, density, spin, orientation, fixed);
        scene.grains.body.back() = static_cast<std::int32_t>(body);
    }
}

template <int D>
void check_bodies_have_grains(const Scene<D>& scene, const toml::array* tables,
                              const std::string& path) {
    // The bodies of the [[body]] tables; the rough walls of [[generate]] follow them.
    const std::size_t count = tables == nullptr ? 0 : tables->size();
    for (std::size_t b = 0; b < count; ++b) {
        if (std::find(scene.grains.body.begin(), scene.grains.body.end(),
                      static_cast<std::int32_t>(b)) == scene.grains.body.end()) {
            throw SceneError(where(tables->get(b)->source(), path) + "[[body]] " +
                             std::to_string(b) +
                             " has no grain: give grains body = " + std::to_string(b));
        }
    }
}

template <int D>
double largest_diameter(const Scene<D>& scene) {
    double d_max = 0.0;
    for (double d : scene.grains.diameter) {
        d_max = std::max(d_max, d);
    }
    return d_max;
}

// The neighbour search of md and cd needs L > 2 (d_max + skin) on periodic axes: a skin given
// in the scene is checked here, where its position is known (the defaults fit by
// construction, core/scene.hpp default_skin).
template <int D>
void check_skin(const TomlFields& f, std::string_view key, const Scene<D>& scene, double skin) {
    if (!f.has(key) || !scene.box.defined) {
        return;
    }
    const double d_max = largest_diameter(scene);
    for (int a = 0; a < D; ++a) {
        const double L = scene.box.upper[a] - scene.box.lower[a];
        if (scene.box.periodic[a] && !(L > 2.0 * (d_max + skin))) {
            std::ostringstream why;
            why << "must be below L/2 − d_max = " << 0.5 * L - d_max << " (periodic axis "
                << axis_name(a) << " of length " << L << ", largest diameter " << d_max
                << "), or a grain could meet two images of another";
            f.fail(key, why.str());
        }
    }
}

template <int D>
void read_methods(Scene<D>& scene, TomlFields& top, const std::string& path,
                  std::string_view text) {
    if (const toml::table* t = sub_table(top, "free")) {
        TomlFields(*t, "[free]", path, text).finish();
    }
    if (const toml::table* t = sub_table(top, "md")) {
        TomlFields f(*t, "[md]", path, text);
        scene.md.timestep = f.number("timestep", Range::non_negative(), 0.0);
        scene.md.timestep_fraction = f.number("timestep_fraction", {0.0, 1.0, true, false}, 0.02);
        scene.md.allow_large_timestep = f.boolean("allow_large_timestep", false);
        scene.md.allow_initial_overlap = f.boolean("allow_initial_overlap", false);
        scene.md.skin = f.number("skin", Range::non_negative(), -1.0);
        scene.md.reference_speed = f.number("reference_speed", Range::positive(), 0.0);
        check_skin<D>(f, "skin", scene, scene.md.skin);
        f.finish();
    }
    if (const toml::table* t = sub_table(top, "cd")) {
        TomlFields f(*t, "[cd]", path, text);
        // Absent, cd cannot run the scene (other methods can); written, it must be a step.
        scene.cd.timestep = f.number("timestep", Range::positive(), 0.0);
        scene.cd.theta = f.number("theta", {0.0, 1.0, true, false}, 0.5);
        scene.cd.solver = f.choice("solver", {"nsgs", "apgd"}, std::string("nsgs"));
        scene.cd.tolerance = f.number("tolerance", Range::positive(), 1e-10);
        scene.cd.max_iterations =
            static_cast<int>(f.integer("max_iterations", 1, 1'000'000'000, 10000));
        scene.cd.residual_interval =
            static_cast<int>(f.integer("residual_interval", 1, 1'000'000, 1));
        scene.cd.over_relaxation = f.number("over_relaxation", Range::open(0.0, 2.0), 1.0);
        scene.cd.fail_on_max_iterations = f.boolean("fail_on_max_iterations", false);
        scene.cd.apgd_coulomb_correction = f.boolean("apgd_coulomb_correction", true);
        scene.cd.detection_distance = f.number("detection_distance", Range::positive(), -1.0);
        check_skin<D>(f, "detection_distance", scene, scene.cd.detection_distance);
        scene.cd.initial_overlap = f.number("initial_overlap", Range::closed(0.0, 0.1), 1e-3);
        scene.cd.stress_filter_time = f.number("stress_filter_time", Range::non_negative(), -1.0);
        scene.cd.fclib_dump = f.string("fclib_dump", std::string());
        scene.cd.fclib_dump_step =
            f.integer("fclib_dump_step", 1, std::numeric_limits<std::int64_t>::max(), -1);
        if (scene.cd.fclib_dump.empty() != (scene.cd.fclib_dump_step < 0)) {
            f.fail(scene.cd.fclib_dump.empty() ? "fclib_dump_step" : "fclib_dump",
                   "fclib_dump and fclib_dump_step go together");
        }
        f.finish();
    }
    if (const toml::table* t = sub_table(top, "ed")) {
        TomlFields f(*t, "[ed]", path, text);
        const std::string neighbours =
            f.choice("neighbours", {"auto", "cells", "lists"}, std::string("auto"));
        scene.ed.neighbours = neighbours == "cells"   ? EdNeighbours::cells
                              : neighbours == "lists" ? EdNeighbours::lists
                                                      : EdNeighbours::automatic;
        scene.ed.skin = f.number("skin", Range::positive(), -1.0);
        scene.ed.tc = f.number("tc", Range::non_negative(), 0.0);
        scene.ed.max_collision_rate = f.number("max_collision_rate", Range::positive(), 0.0);
        scene.ed.max_events_per_interval =
            f.integer("max_events_per_interval", 1, std::numeric_limits<std::int64_t>::max(), 0);
        scene.ed.frame_collisions = f.integer("frame_collisions", 0, std::int64_t{1} << 40, 100000);
        scene.ed.renumber_every = f.integer("renumber_every", 0, std::int64_t{1} << 40, 50);
        f.finish();
    }
    if (const toml::table* t = sub_table(top, "measure")) {
        TomlFields f(*t, "[measure]", path, text);
        scene.measure.axis = static_cast<int>(f.integer("axis", 0, D - 1, -1));
        scene.measure.excluded_layers = f.number("excluded_layers", Range::non_negative(), 0.0);
        scene.measure.layer_thickness = f.number("layer_thickness", Range::non_negative(), 0.0);
        scene.measure.profile_every =
            f.integer("profile_every", 0, std::numeric_limits<std::int64_t>::max(), 100);
        scene.measure.min_contacts = static_cast<int>(f.integer("min_contacts", 1, 64, 0));
        scene.measure.force_threshold = f.number("force_threshold", Range::closed(0.0, 1.0), 1e-6);
        scene.measure.mobilisation_tolerance =
            f.number("mobilisation_tolerance", Range::closed(0.0, 1.0), 1e-3);
        f.finish();
    }
}

// Periodic axes must be long enough that a grain never touches two images of another grain,
// nor its own image: L > 2 d_max (the neighbour search relies on it).
template <int D>
void check_periodic_lengths(const Scene<D>& scene, const toml::table* box_table,
                            const std::string& path) {
    if (!scene.box.defined || scene.grain_count() == 0) {
        return;
    }
    const double d_max = largest_diameter(scene);
    for (int a = 0; a < D; ++a) {
        const double L = scene.box.upper[a] - scene.box.lower[a];
        if (scene.box.periodic[a] && !(L > 2.0 * d_max)) {
            std::ostringstream why;
            why << "[box] periodic axis " << axis_name(a) << " has length " << L
                << ": it must exceed twice the largest diameter (" << 2.0 * d_max << ")";
            throw SceneError(where(box_table->source(), path) + why.str());
        }
    }
}

template <int D>
Scene<D> read_scene(TomlFields& top, const std::string& path, std::string_view text,
                    std::span<const std::string> overrides) {
    Scene<D> scene;
    scene.source_name = path;
    scene.source_text = std::string(text);
    scene.overrides.assign(overrides.begin(), overrides.end());

    scene.duration = top.number("duration", Range::positive());
    scene.output_interval = top.number("output_interval", Range::positive(), scene.duration / 100);
    if (scene.output_interval > scene.duration) {
        top.fail("output_interval", "must not exceed duration");
    }
    const double frames = output_instant_count(scene.duration, scene.output_interval);
    if (frames > max_output_frames) {
        std::ostringstream why;
        why << "gives " << frames << " output frames over duration " << scene.duration
            << ": at most " << static_cast<long long>(max_output_frames)
            << " are allowed (docs/scene-file.md, \"Input limits\")";
        top.fail("output_interval", why.str());
    }
    scene.seed = static_cast<std::uint64_t>(
        top.integer("seed", 0, std::numeric_limits<std::int64_t>::max(), 1));
    scene.gravity = top.vector<D>("gravity", Vec<D>::Zero());
    top.string("description", std::string());
    const std::string from = top.string("from", std::string());
    scene.from_frame = top.integer("from_frame", 0, std::numeric_limits<std::int32_t>::max(), -1);
    if (!from.empty()) {
        // Relative to the scene file's directory, as a scene and its runs usually sit together.
        const std::filesystem::path p(from);
        scene.from =
            p.is_absolute() ? p.string() : (std::filesystem::path(path).parent_path() / p).string();
    } else if (scene.from_frame >= 0) {
        top.fail("from_frame", "needs `from`, the run file to continue");
    }

    scene.law = read_law(sub_table(top, "law"), path, text, D);
    const toml::table* box_table = sub_table(top, "box");
    scene.box = read_box<D>(box_table, path, text);
    if (const toml::table* cell_table = sub_table(top, "cell")) {
        if (box_table != nullptr) {
            throw SceneError(where(cell_table->source(), path) +
                             "[cell] replaces [box] (a periodic cell on every axis): give one "
                             "of them");
        }
        read_cell<D>(scene, cell_table, path, text);
        box_table = cell_table;
    }
    read_walls<D>(scene, top.table_array("wall"), path, text);
    const toml::array* body_tables = top.table_array("body");
    read_bodies<D>(scene, body_tables, path, text);
    read_grains<D>(scene, top.table_array("grain"), path, text);
    read_generators<D>(scene, top.table_array("generate"), path, text);
    check_bodies_have_grains<D>(scene, body_tables, path);
    check_periodic_lengths<D>(scene, box_table, path);
    read_methods<D>(scene, top, path, text);
    read_stage_tables<D>(scene, top.table_array("stage"), path, text);
    top.finish();
    validate(scene);
    return scene;
}

// The document of `text` with `overrides` applied, read; with its stages' scenes when
// `with_stages` (a stage's own scene is read without: its stages are the base's).
AnyScene read_document(std::string_view text, const std::string& path,
                       std::span<const std::string> overrides, bool with_stages);

template <int D>
void read_stage_scenes(Scene<D>& scene) {
    for (std::size_t s = 0; s < scene.stages.size(); ++s) {
        const std::size_t k = s + 1;
        const std::vector<std::string> overrides = stage_overrides(scene, k);
        std::shared_ptr<Scene<D>> stage;
        try {
            stage = std::make_shared<Scene<D>>(std::get<Scene<D>>(
                read_document(scene.source_text, scene.source_name, overrides, false)));
        } catch (const SceneError& e) {
            throw SceneError(stage_message(k, e.what()));
        }
        check_stage(scene, *stage, k);
        scene.stages[s].scene = std::move(stage);
    }
}

AnyScene read_document(std::string_view text, const std::string& path,
                       std::span<const std::string> overrides, bool with_stages) {
    check_nesting(text, path);
    toml::table doc;
    try {
        doc = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
        throw SceneError(where(e.source(), path) +
                         "malformed TOML: " + std::string(e.description()));
    }
    for (const std::string& assignment : overrides) {
        apply_override(doc, assignment);
    }
    TomlFields top(doc, "", path, text);
    const int dimension = static_cast<int>(top.integer("dimension", 2, 3));
    if (dimension == 2) {
        Scene<2> scene = read_scene<2>(top, path, text, overrides);
        if (with_stages) {
            read_stage_scenes(scene);
        }
        return scene;
    }
    Scene<3> scene = read_scene<3>(top, path, text, overrides);
    if (with_stages) {
        read_stage_scenes(scene);
    }
    return scene;
}

} // namespace

AnyScene read_scene_text(std::string_view text, std::string_view source_name,
                         std::span<const std::string> overrides) {
    return read_document(text, std::string(source_name), overrides, true);
}

AnyScene read_scene_file(const std::filesystem::path& path,
                         std::span<const std::string> overrides) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw SceneError(path.string() + ": cannot open the scene file");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return read_scene_text(text.str(), path.string(), overrides);
}

int dimension_of(const AnyScene& scene) {
    return scene.index() == 0 ? 2 : 3;
}

} // namespace grains
