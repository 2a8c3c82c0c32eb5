// cd with a driven boundary (docs/theory/cd.md, "Driven boundaries"): rigid bodies of glued grains
// under an imposed force or velocity, and load-controlled walls, as bodies of the step problem.
//
// Scenes: 2D disks of d = 1, ρ = 1 (m = π/4) under g = 1, e_N = 0 (a grain or body that reaches
// a contact stops there: the servo's start velocity F_ext/g_p is an impact), Δt = 10⁻³,
// τ = 10⁻¹⁰.
//
// Tolerances at rest. The solver stops at ‖ε‖ ≤ τ s, s = max(‖q̃‖, ‖r‖, ‖U‖); at a closed contact
// well inside the cone the natural map is U itself, so every relative normal velocity is below
// τ s (e_N = 0: U = u⁺). A body or wall resting on a chain of c contacts down to the floor then
// moves at |v| ≤ √c τ s (the sum of c terms of a vector of norm ≤ τ s), and its own law ties its
// load to that velocity exactly: a servo's load is −F_ext + g_p v⁺, a mass's −F_ext +
// M (v⁺ − v⁻)/Δt, so the load errors are below g_p √c τ s and 2 M √c τ s/Δt. The floor carries
// the grains' weight and the load above, less Σ m v⁺/Δt over the bed: below that plus
// √n_bed m τ s/Δt. s is computed from the scene's free velocities and the exact percussions.
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

using namespace grains;
using namespace grains::cd_validation;

namespace {

namespace cd_boundary {

constexpr double dt = 1e-3;
constexpr double pi = std::numbers::pi;

Scene<2> base_scene(double duration) {
    Scene<2> s;
    s.duration = duration;
    s.output_interval = duration;
    s.gravity = Vec<2>(0.0, -1.0);
    s.law.friction = 0.5;
    s.law.restitution = 0.0;
    s.cd.timestep = dt;
    s.cd.tolerance = 1e-10;
    s.cd.max_iterations = 100000;
    return s;
}

Wall<2> floor_wall() {
    Wall<2> w;
    w.point = Vec<2>::Zero();
    w.normal = Vec<2>(0.0, 1.0);
    return w;
}

void add_disk(Scene<2>& s, double x, double y, std::int32_t body = -1, bool fixed = false,
              const Vec<2>& v = Vec<2>::Zero()) {
    add_grain<2>(s, Vec<2>(x, y), v, 1.0, 1.0, 0.0, identity_orientation<2>(), fixed);
    s.grains.body.back() = body;
}

// Adds a wall; the scene's initial state holds its point (as the scene reader writes it).
void add_wall(Scene<2>& s, const Wall<2>& w) {
    s.walls.push_back(w);
    s.initial.wall_point.push_back(w.point);
    s.initial.wall_velocity.push_back(w.velocity);
    s.initial.wall_force.push_back(Vec<2>::Zero());
}

// The value of the boundary series `name` at the state (the columns the run loop writes).
double series(const Scene<2>& scene, const State<2>& state, const std::string& name) {
    const BoundaryMotion<2> motion(scene);
    const std::vector<std::string> names = motion.series_names();
    std::vector<double> values(names.size());
    motion.series_values(state, values);
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k] == name) {
            return values[k];
        }
    }
    FAIL("no series " << name);
    return 0.0;
}

// Runs to t, then one more output interval of ten steps at rest: the loads are interval means
// (docs/theory/cd.md, "Loads"), and the first interval's holds the impact of the first step.
template <int D>
void run_to(ContactDynamics<D>& cd, State<D>& s, double t) {
    cd.advance(s, t);
    cd.advance(s, t + 10.0 * dt);
}

// A bed of k free grains on the floor, side by side, and above each a grain of body 0 (grains
// 0 … k − 1, so that their contacts with the bed are turned round in the problem): the body is
// pressed down by F, its horizontal axis held.
Scene<2> pressed_body(int k, double F, double servo_gain, double mass) {
    Scene<2> s = base_scene(0.1);
    add_wall(s, floor_wall());
    Body<2> body;
    body.control = {AxisControl::velocity, AxisControl::force};
    body.force = Vec<2>(0.0, -F);
    body.servo_gain = servo_gain;
    body.mass = mass;
    add_body(s, body);
    for (int c = 0; c < k; ++c) {
        add_disk(s, c, 1.5, 0);
    }
    for (int c = 0; c < k; ++c) {
        add_disk(s, c, 0.5);
    }
    return s;
}

void check_pressed_body(double servo_gain, double mass) {
    const int k = 6;
    const double F = 3.0, m = pi / 4.0, g = 1.0;
    const Scene<2> scene = pressed_body(k, F, servo_gain, mass);
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    run_to(cd, s, scene.duration);
    // s: the free relative velocities are g Δt (bed on floor) and the body's free velocity less
    // the bed's; the exact percussions F Δt/k (body on bed) and (F/k + m g) Δt (bed on floor).
    const double body_free =
        servo_gain > 0.0 ? F / servo_gain : F * dt / mass; // downwards, the start velocity 0
    const double q = std::sqrt(k * (std::pow(g * dt, 2) + std::pow(body_free - g * dt, 2)));
    const double r = std::sqrt(k * (std::pow(F / k * dt, 2) + std::pow((F / k + m * g) * dt, 2)));
    const double tau_s = scene.cd.tolerance * std::max(q, r);
    const double v_bound = std::sqrt(2.0) * tau_s; // body → bed → floor: two contacts
    const double body_bound = servo_gain > 0.0 ? servo_gain * v_bound : 2.0 * mass * v_bound / dt;
    const double floor_bound = body_bound + std::sqrt(double(k)) * m * tau_s / dt;
    const double body_load = series(scene, s, "body_0_force_y");
    const double floor_load = series(scene, s, "wall_0_load");
    INFO("servo_gain " << servo_gain << ", mass " << mass << ": body load " << body_load
                       << " (error " << body_load - F << ", bound " << body_bound
                       << "), floor load " << floor_load << " (error "
                       << floor_load - (k * m * g + F) << ", bound " << floor_bound << ")");
    CHECK(std::abs(body_load - F) <= body_bound); // minus the imposed force (0, −F)
    // The warm start (the last step's percussions, slot included) already meets the tolerance
    // at rest: one sweep.
    CHECK(cd.last_solve().iterations == 1);
    CHECK(std::abs(series(scene, s, "body_0_force_x")) <= body_bound);
    CHECK(std::abs(floor_load - (k * m * g + F)) <= floor_bound);
    CHECK(std::abs(s.body_velocity[0].y()) <= v_bound);
    CHECK(s.body_velocity[0].x() == 0.0);
    // At rest after the impact of the first step: the body's grains kept their arrangement.
    // (one rounding of x_i(0) + x, of at most ε |x_i(0)| ≤ 6 ε here)
    for (int c = 0; c < k; ++c) {
        CHECK((s.position[c] - scene.initial.position[c] - s.body_displacement[0]).norm() <=
              6.0 * std::numeric_limits<double>::epsilon() * scene.initial.position[c].norm());
    }
    CHECK(std::abs(s.body_displacement[0].y()) <= 2 * dt * std::max(body_free, v_bound));
}

// A column of k grains on the floor and a lid, wall 1 (normal −y), in contact with the top one,
// load-controlled with pressure P over the area A = 1.
Scene<2> lidded_column(int k, double P, double servo_gain, double mass) {
    Scene<2> s = base_scene(0.1);
    add_wall(s, floor_wall());
    Wall<2> lid;
    lid.point = Vec<2>(0.0, k);
    lid.normal = Vec<2>(0.0, -1.0);
    lid.pressure = P;
    lid.area = 1.0;
    lid.servo_gain = servo_gain;
    lid.mass = mass;
    add_wall(s, lid);
    for (int c = 0; c < k; ++c) {
        add_disk(s, 0.0, c + 0.5);
    }
    return s;
}

void check_lidded_column(double servo_gain, double mass) {
    const int k = 5;
    const double P = 2.0, m = pi / 4.0, g = 1.0;
    const Scene<2> scene = lidded_column(k, P, servo_gain, mass);
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    run_to(cd, s, scene.duration);
    // Contacts: lid–top, k − 1 pairs, bottom–floor; exact percussions P Δt + j m g Δt below the
    // j-th grain from the top.
    const double lid_free = servo_gain > 0.0 ? P / servo_gain : P * dt / mass;
    double r2 = std::pow(P * dt, 2), q2 = std::pow(lid_free - g * dt, 2) + std::pow(g * dt, 2);
    for (int j = 1; j <= k; ++j) {
        r2 += std::pow((P + j * m * g) * dt, 2);
    }
    const double tau_s = scene.cd.tolerance * std::max(std::sqrt(q2), std::sqrt(r2));
    const double v_bound = std::sqrt(k + 1.0) * tau_s;
    const double lid_bound = servo_gain > 0.0 ? servo_gain * v_bound : 2.0 * mass * v_bound / dt;
    const double floor_bound = lid_bound + m * tau_s / dt;
    const double lid_load = series(scene, s, "wall_1_load");
    const double floor_load = series(scene, s, "wall_0_load");
    INFO("servo_gain " << servo_gain << ", mass " << mass << ": lid load " << lid_load << " (error "
                       << lid_load - P << ", bound " << lid_bound << "), floor load " << floor_load
                       << " (error " << floor_load - (k * m * g + P) << ")");
    CHECK(std::abs(lid_load - P) <= lid_bound); // N → P A
    CHECK(cd.last_solve().iterations == 1);     // warm start, as for the body
    CHECK(std::abs(floor_load - (k * m * g + P)) <= floor_bound);
    CHECK(std::abs(s.wall_velocity[1].dot(scene.walls[1].normal)) <= v_bound);
    CHECK(s.wall_velocity[1].x() == 0.0);
}

// A layer of free grains on a rough floor, body 0 (a row of `length` glued grains on y = 0.5,
// x = 0 … length − 1), periodic along x with L = length; `layer` grains side by side just above
// it. `glued`: the floor is body 0 under the imposed velocity `program`; otherwise its grains
// are fixed grains with the velocity program.constant (the same floor described the other way).
Scene<2> sheared_layer(int length, int layer, const VelocityProgram<2>& program, bool glued,
                       double duration) {
    Scene<2> s = base_scene(duration);
    s.box.defined = true;
    s.box.lower = Vec<2>(-0.5, 0.0);
    s.box.upper = Vec<2>(length - 0.5, 10.0);
    s.box.periodic = {true, false};
    if (glued) {
        Body<2> body;
        body.velocity = program;
        add_body(s, body);
    }
    for (int c = 0; c < length; ++c) {
        add_disk(s, c, 0.5, glued ? 0 : -1, /*fixed=*/!glued,
                 glued ? Vec<2>::Zero() : program.constant);
    }
    for (int c = 0; c < layer; ++c) {
        add_disk(s, c + 0.5, 0.5 + std::sqrt(3.0) / 2.0 + 0.01);
    }
    return s;
}

} // namespace cd_boundary

} // namespace

TEST_CASE("cd: a massive lid on nothing flies v = v0 + (P A/M) t", "[cd][boundary]") {
    // The θ-scheme of a constant acceleration a = P A/M from v0 (along n) is, exactly,
    // v_K = v0 + K a Δt and x_K = x0 + v0 t + a t²/2 + (θ − ½) a Δt t; the K additions of the
    // run round each to ε of the result: |error| ≤ K ε |x|, 10⁻¹³ for K = 1000 at |x|, |v| ≤ 10.
    for (const double theta : {0.5, 1.0}) {
        Scene<2> scene = cd_boundary::base_scene(1.0);
        scene.cd.theta = theta;
        cd_boundary::add_wall(scene, cd_boundary::floor_wall());
        Wall<2> lid;
        lid.point = Vec<2>(0.0, 8.0);
        lid.normal = Vec<2>(0.0, -1.0);
        lid.velocity = Vec<2>(0.3, -0.2); // tangential 0.3 imposed, v0 = 0.2 along n
        lid.pressure = 3.0;
        lid.area = 2.0;
        lid.mass = 6.0;
        cd_boundary::add_wall(scene, lid);
        cd_boundary::add_disk(scene, 0.0, 0.5);
        ContactDynamics<2> cd(scene);
        State<2> s = scene.initial;
        cd.start(s);
        const double a = 1.0, v0 = 0.2;
        for (const double t : {0.25, 0.5, 1.0}) {
            cd.advance(s, t);
            const double vn = v0 + a * t;
            const double shift = v0 * t + 0.5 * a * t * t + (theta - 0.5) * a * cd_boundary::dt * t;
            INFO("θ = " << theta << ", t = " << t);
            CHECK(std::abs(s.wall_velocity[1].dot(lid.normal) - vn) <= 1e-13);
            CHECK(s.wall_velocity[1].x() == 0.3);
            CHECK(std::abs(s.wall_point[1].y() - (8.0 - shift)) <= 1e-13);
            CHECK(std::abs(s.wall_point[1].x() - 0.3 * t) <= 1e-13);
            CHECK(cd_boundary::series(scene, s, "wall_1_load") == 0.0);
        }
    }
}

TEST_CASE("cd: a body of imposed velocity shearing a layer lands on the imposed displacement",
          "[cd][boundary]") {
    // Speeds up to 0.5 then constant: the program's displacement is exact (trapezoids), and the
    // body's displacement is assigned from it, so equal bitwise; its grains are x_i(0) + x less
    // their wraps, one or two roundings of x_i(0) + x (≤ 2 ε L).
    VelocityProgram<2> program;
    program.time = {0.0, 0.2, 1.0};
    program.value = {Vec<2>::Zero(), Vec<2>(0.5, 0.0), Vec<2>(0.5, 0.0)};
    const int length = 10, layer = 6;
    const Scene<2> scene = cd_boundary::sheared_layer(length, layer, program, true, 0.6);
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    for (const double t : {0.2, 0.4, 0.6}) {
        cd.advance(s, t);
        INFO("t = " << t);
        CHECK(s.body_displacement[0] == program.displacement(t));
        CHECK(s.body_velocity[0] == program.at(t));
        for (int c = 0; c < length; ++c) {
            const Vec<2> unwrapped = s.position[c] + scene.box.offset(s.image[c]);
            const Vec<2> expected = scene.initial.position[c] + program.displacement(t);
            CHECK((unwrapped - expected).norm() <=
                  2.0 * std::numeric_limits<double>::epsilon() * length);
            CHECK(s.velocity[c] == program.at(t));
        }
    }
    // The layer is dragged along x by the friction of the floor, and pulls back on it.
    double mean_vx = 0.0;
    for (int c = length; c < length + layer; ++c) {
        mean_vx += s.velocity[c].x() / layer;
    }
    CHECK(mean_vx > 0.1);
    CHECK(cd_boundary::series(scene, s, "body_0_force_x") < 0.0);
    CHECK(cd_boundary::series(scene, s, "body_0_force_y") < 0.0);
}

TEST_CASE("cd: a body of imposed velocity is the same floor as fixed grains of that velocity",
          "[cd][boundary]") {
    // The same contacts enter the same problem: a contact on a grain of a body of imposed
    // motion is wall-like (its end moves with the body's velocity, 1/m = 0 and no write), one on
    // a fixed grain reads that grain's velocity and writes nothing it reads back (1/m = 0), and
    // a contact turned round (the body's grain first) gives bitwise the same u_c, r_c and W̃_cc.
    // The free grains form one component either way (side by side in one row), so nsgs sweeps
    // the same contacts in the same order. What differs: a fixed grain's position is summed
    // step by step, x += Δt v, the body's grains are put at x_i(0) + v t; and the round-off
    // floor of the stopping test sums the same terms in another order. At rest the two runs are
    // bitwise the same (asserted). At speed 0.5 the fixed floor's positions differ from
    // x_i(0) + v t by the K = 500 roundings of x += Δt v, at most K ε |x| = 5.5e-13 (|x| ≤ 10),
    // and the layer, riding on it, differs by as much through its contact normals: asserted
    // 1e-12; measured 1.8e-14 in position, 5.5e-14 in velocity.
    const int length = 10, layer = 6;
    for (const double speed : {0.0, 0.5}) {
        VelocityProgram<2> program;
        program.constant = Vec<2>(speed, 0.0);
        const Scene<2> glued = cd_boundary::sheared_layer(length, layer, program, true, 0.5);
        const Scene<2> fixed = cd_boundary::sheared_layer(length, layer, program, false, 0.5);
        ContactDynamics<2> a(glued), b(fixed);
        State<2> sa = glued.initial, sb = fixed.initial;
        a.start(sa);
        b.start(sb);
        double position = 0.0, velocity = 0.0;
        for (const double t : {0.1, 0.2, 0.3, 0.4, 0.5}) {
            a.advance(sa, t);
            b.advance(sb, t);
            for (int c = length; c < length + layer; ++c) {
                position = std::max(position, (sa.position[c] - sb.position[c]).norm());
                velocity = std::max(velocity, (sa.velocity[c] - sb.velocity[c]).norm());
            }
        }
        WARN("floor speed " << speed << ": largest difference of the layer, position " << position
                            << ", velocity " << velocity);
        if (speed == 0.0) {
            CHECK(position == 0.0);
            CHECK(velocity == 0.0);
        } else {
            CHECK(position <= 1e-12);
            CHECK(velocity <= 1e-12);
        }
    }
}

TEST_CASE("cd: a body pressed by a servo force on a bed carries minus that force",
          "[cd][boundary]") {
    cd_boundary::check_pressed_body(/*servo_gain=*/10.0, /*mass=*/0.0);
}

TEST_CASE("cd: a massive body pressed by a force on a bed carries minus that force",
          "[cd][boundary]") {
    cd_boundary::check_pressed_body(/*servo_gain=*/0.0, /*mass=*/5.0);
}

TEST_CASE("cd: a servo lid on a column carries P A", "[cd][boundary]") {
    cd_boundary::check_lidded_column(/*servo_gain=*/10.0, /*mass=*/0.0);
}

TEST_CASE("cd: a massive lid on a column carries P A", "[cd][boundary]") {
    cd_boundary::check_lidded_column(/*servo_gain=*/0.0, /*mass=*/5.0);
}

TEST_CASE("cd: a servo lid read from a scene file presses a 3D column with P A", "[cd][boundary]") {
    // [[wall]] pressure with the area of the periodic cross-section (A = 3 × 3, the reader's),
    // on two spheres (m = π/6) on a floor: N → P A to the bound of the top of the file, three
    // contacts in the chain.
    const std::string text = R"(dimension = 3
duration = 0.05
output_interval = 0.05
gravity = [0.0, -1.0, 0.0]
[law]
friction = 0.5
restitution = 0.0
[cd]
timestep = 1e-3
tolerance = 1e-10
max_iterations = 100000
[box]
lower = [0.0, 0.0, 0.0]
upper = [3.0, 10.0, 3.0]
periodic = [true, false, true]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[wall]]
point = [0.0, 2.0, 0.0]
normal = [0.0, -1.0, 0.0]
pressure = 0.5
servo_gain = 20.0
[[grain]]
position = [1.5, 0.5, 1.5]
diameter = 1.0
density = 1.0
[[grain]]
position = [1.5, 1.5, 1.5]
diameter = 1.0
density = 1.0
)";
    const Scene<3> scene = std::get<Scene<3>>(read_scene_text(text, "lid_3d.toml"));
    REQUIRE(scene.walls[1].area == 9.0);
    ContactDynamics<3> cd(scene);
    State<3> s = scene.initial;
    cd.start(s);
    cd_boundary::run_to(cd, s, scene.duration);
    const double PA = 4.5, g_p = 20.0, m = cd_boundary::pi / 6.0, dt = cd_boundary::dt;
    const double q =
        std::sqrt(std::pow(PA / g_p - dt, 2) + 2.0 * std::pow(dt, 2)); // lid, pair, floor
    const double r = dt * std::sqrt(PA * PA + std::pow(PA + m, 2) + std::pow(PA + 2.0 * m, 2));
    const double v_bound = std::sqrt(3.0) * scene.cd.tolerance * std::max(q, r);
    const BoundaryMotion<3> motion(scene);
    std::vector<double> values(motion.series_names().size());
    motion.series_values(s, values);
    // wall_0: displacement, load, force ×3; wall_1: displacement, load, …
    const double floor_load = values[1], lid_load = values[6];
    INFO("lid load " << lid_load << " (error " << lid_load - PA << ", bound " << g_p * v_bound
                     << "), floor load " << floor_load);
    CHECK(std::abs(lid_load - PA) <= g_p * v_bound);
    CHECK(std::abs(floor_load - (PA + 2.0 * m)) <= g_p * v_bound + m * v_bound / dt);
}

TEST_CASE("cd: a body loaded off its centre reports the torque of its load", "[cd][boundary]") {
    // Body 0 is two grains side by side (x = 0, 1; centre x = 0.5), pressed down by F (servo)
    // onto one free grain under its grain 0, on the floor. Its rotation is held, so it rests
    // with the load F ŷ on grain 0 alone: the torque about the centre is r_0 × F with r_0 =
    // (−0.5, 0), i.e. −F/2, and the contact's own lever arm (along the vertical normal) adds
    // nothing. The force error is below g_p √2 τ s (top of the file), the torque's half of it.
    Scene<2> scene = cd_boundary::base_scene(0.05);
    cd_boundary::add_wall(scene, cd_boundary::floor_wall());
    Body<2> body;
    body.control = {AxisControl::velocity, AxisControl::force};
    body.force = Vec<2>(0.0, -2.0);
    body.servo_gain = 10.0;
    add_body(scene, body);
    cd_boundary::add_disk(scene, 0.0, 1.5, 0);
    cd_boundary::add_disk(scene, 1.0, 1.5, 0);
    cd_boundary::add_disk(scene, 0.0, 0.5);
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    cd_boundary::run_to(cd, s, scene.duration);
    const double F = 2.0, m = cd_boundary::pi / 4.0, dt = cd_boundary::dt;
    const double q = std::sqrt(std::pow(dt, 2) + std::pow(F / 10.0 - dt, 2));
    const double r = dt * std::sqrt(F * F + std::pow(F + m, 2));
    const double bound = 10.0 * std::sqrt(2.0) * scene.cd.tolerance * std::max(q, r);
    const double force = cd_boundary::series(scene, s, "body_0_force_y");
    const double torque = cd_boundary::series(scene, s, "body_0_torque");
    INFO("force " << force << ", torque " << torque << ", bound " << bound);
    CHECK(std::abs(force - F) <= bound);
    CHECK(std::abs(torque + 0.5 * F) <= 0.5 * bound);
}

TEST_CASE("cd: a massive body read from a scene file rests on a 3D bed with minus its force",
          "[cd][boundary]") {
    // [[body]] with control, force and mass: one glued sphere (grain 0, so its contact is turned
    // round in the problem) pressed down by 2 on a free sphere on the floor. Loads to the bound
    // of the top of the file (a mass: 2 M √2 τ s/Δt).
    const std::string text = R"(dimension = 3
duration = 0.05
output_interval = 0.05
gravity = [0.0, -1.0, 0.0]
[law]
friction = 0.5
restitution = 0.0
[cd]
timestep = 1e-3
tolerance = 1e-10
max_iterations = 100000
[box]
lower = [0.0, 0.0, 0.0]
upper = [3.0, 10.0, 3.0]
periodic = [true, false, true]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[body]]
control = ["velocity", "force", "velocity"]
force = [0.0, -2.0, 0.0]
mass = 4.0
[[grain]]
position = [1.5, 1.5, 1.5]
diameter = 1.0
density = 1.0
body = 0
[[grain]]
position = [1.5, 0.5, 1.5]
diameter = 1.0
density = 1.0
)";
    const Scene<3> scene = std::get<Scene<3>>(read_scene_text(text, "body_3d.toml"));
    ContactDynamics<3> cd(scene);
    State<3> s = scene.initial;
    cd.start(s);
    cd_boundary::run_to(cd, s, scene.duration);
    const double F = 2.0, M = 4.0, m = cd_boundary::pi / 6.0, dt = cd_boundary::dt;
    const double q = std::sqrt(std::pow(dt, 2) + std::pow(F * dt / M - dt, 2));
    const double r = dt * std::sqrt(F * F + std::pow(F + m, 2));
    const double tau_s = scene.cd.tolerance * std::max(q, r);
    const double body_bound = 2.0 * M * std::sqrt(2.0) * tau_s / dt;
    const BoundaryMotion<3> motion(scene);
    const std::vector<std::string> names = motion.series_names();
    std::vector<double> values(names.size());
    motion.series_values(s, values);
    auto value = [&](const std::string& name) {
        const auto it = std::find(names.begin(), names.end(), name);
        REQUIRE(it != names.end());
        return values[static_cast<std::size_t>(it - names.begin())];
    };
    INFO("body load " << value("body_0_force_y") << ", bound " << body_bound << ", floor load "
                      << value("wall_0_load"));
    CHECK(std::abs(value("body_0_force_y") - F) <= body_bound);
    CHECK(std::abs(value("wall_0_load") - (F + m)) <= body_bound + m * tau_s / dt);
    CHECK(s.body_velocity[0].x() == 0.0);
    CHECK(s.body_velocity[0].z() == 0.0);
    CHECK(std::abs(s.body_velocity[0].y()) <= std::sqrt(2.0) * tau_s);
}
