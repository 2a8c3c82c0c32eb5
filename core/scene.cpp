#include "core/scene.hpp"

#include "core/errors.hpp"
#include "core/scene_limits.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace grains {

template <int D>
void add_grain(Scene<D>& scene, const Vec<D>& position, const Vec<D>& velocity, double diameter,
               double density, const Spin<D>& angular_velocity, const Orientation<D>& orientation,
               bool fixed) {
    GrainProperties& g = scene.grains;
    g.diameter.push_back(diameter);
    g.density.push_back(density);
    const double m = grain_mass<D>(diameter, density);
    g.mass.push_back(m);
    g.inertia.push_back(grain_inertia<D>(m, diameter));
    g.fixed.push_back(fixed ? 1 : 0);
    g.body.push_back(-1);

    State<D>& s = scene.initial;
    s.position.push_back(position);
    s.velocity.push_back(velocity);
    s.angular_velocity.push_back(angular_velocity);
    s.orientation.push_back(orientation);
    s.image.push_back(ImageCount<D>::Zero());
}

namespace {

// k·Δ for k = 0 … last_index, then duration itself if it is not among them; the relative slack
// keeps an instant that is duration up to round-off.
double last_index(double duration, double interval) {
    return std::floor(duration / interval * (1.0 + 1e-12));
}

bool duration_appended(double duration, double interval) {
    return duration - std::min(last_index(duration, interval) * interval, duration) >
           1e-12 * duration;
}

} // namespace

double output_instant_count(double duration, double interval) {
    const double last = last_index(duration, interval);
    if (!std::isfinite(last)) {
        return last;
    }
    return last + 1.0 + (duration_appended(duration, interval) ? 1.0 : 0.0);
}

double output_instant(std::size_t k, double duration, double interval) {
    // k·Δ rather than an accumulated sum, so that the instants carry no drift.
    const double t = static_cast<double>(k) * interval;
    return static_cast<double>(k) > last_index(duration, interval) ? duration
                                                                   : std::min(t, duration);
}

namespace {

template <int D>
bool finite(const Vec<D>& v) {
    return v.allFinite();
}

[[noreturn]] void fail(const std::string& what) {
    throw SceneError("scene: " + what);
}

// The driven boundary: every body has grains, every grain names an existing body, a force axis
// has exactly one of servo gain and mass, a load-controlled wall an area.
template <int D>
void validate_boundary(const Scene<D>& scene) {
    const std::size_t bodies = scene.bodies.size();
    std::vector<std::size_t> members(bodies, 0);
    for (std::size_t i = 0; i < scene.grains.size(); ++i) {
        const std::int32_t b = scene.grains.body[i];
        if (b < -1 || (b >= 0 && static_cast<std::size_t>(b) >= bodies)) {
            fail("grain " + std::to_string(i) + ": body " + std::to_string(b) +
                 " does not exist (" + std::to_string(bodies) + " bodies)");
        }
        if (b >= 0) {
            if (scene.grains.fixed[i]) {
                fail("grain " + std::to_string(i) + ": a grain of a body cannot also be fixed");
            }
            ++members[static_cast<std::size_t>(b)];
        }
    }
    auto check_response = [](const std::string& name, double gain, double mass) {
        if (!(gain >= 0.0 && mass >= 0.0 && std::isfinite(gain) && std::isfinite(mass)) ||
            (gain > 0.0) == (mass > 0.0)) {
            fail(name + "a force-controlled motion needs exactly one of servo_gain > 0 and "
                        "mass > 0");
        }
    };
    for (std::size_t b = 0; b < bodies; ++b) {
        const Body<D>& body = scene.bodies[b];
        const std::string name = "body " + std::to_string(b) + ": ";
        if (members[b] == 0) {
            fail(name + "has no grain");
        }
        if (!finite<D>(body.force) || !finite<D>(body.velocity.constant)) {
            fail(name + "force and velocity must be finite");
        }
        const VelocityProgram<D>& p = body.velocity;
        if (p.time.size() != p.value.size() || (p.scheduled() && p.time.front() != 0.0)) {
            fail(name + "a velocity schedule starts at t = 0 with one velocity a time");
        }
        for (std::size_t k = 1; k < p.time.size(); ++k) {
            if (!(p.time[k] > p.time[k - 1]) || !std::isfinite(p.time[k])) {
                fail(name + "velocity schedule times must increase");
            }
        }
        if (body.any_force_axis()) {
            check_response(name, body.servo_gain, body.mass);
            if (p.scheduled()) {
                fail(name + "a velocity schedule needs every axis under velocity control");
            }
        }
    }
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        const Wall<D>& wall = scene.walls[w];
        if (!wall.load_controlled()) {
            continue;
        }
        const std::string name = "wall " + std::to_string(w) + ": ";
        if (!std::isfinite(wall.pressure) || !(wall.area > 0.0) || !std::isfinite(wall.area)) {
            fail(name + "a load-controlled wall needs a finite pressure and an area > 0");
        }
        check_response(name, wall.servo_gain, wall.mass);
    }
}

} // namespace

template <int D>
double default_skin(const Scene<D>& scene) {
    const std::vector<double>& d = scene.grains.diameter;
    if (d.empty()) {
        return 0.1;
    }
    double sum = 0.0;
    double d_max = 0.0;
    for (double x : d) {
        sum += x;
        d_max = std::max(d_max, x);
    }
    double skin = 0.1 * sum / static_cast<double>(d.size());
    if (scene.box.defined) {
        for (int a = 0; a < D; ++a) {
            if (scene.box.periodic[a]) {
                const double room = 0.5 * (scene.box.upper[a] - scene.box.lower[a]) - d_max;
                skin = std::min(skin, 0.5 * room);
            }
        }
    }
    return skin;
}

template <int D>
void validate(const Scene<D>& scene) {
    std::ostringstream why;
    if (!(scene.duration > 0.0) || !std::isfinite(scene.duration)) {
        fail("duration must be > 0");
    }
    if (!(scene.output_interval > 0.0) || !std::isfinite(scene.output_interval)) {
        fail("output_interval must be > 0");
    }
    if (output_instant_count(scene.duration, scene.output_interval) > max_output_frames) {
        fail("output_interval gives more than 1e7 output frames (the limit)");
    }
    if (!finite<D>(scene.gravity)) {
        fail("gravity must be finite");
    }
    const GrainProperties& g = scene.grains;
    const State<D>& s = scene.initial;
    const std::size_t n = g.size();
    if (g.density.size() != n || g.mass.size() != n || g.inertia.size() != n ||
        g.fixed.size() != n || g.body.size() != n || s.position.size() != n ||
        s.velocity.size() != n || s.angular_velocity.size() != n || s.orientation.size() != n ||
        s.image.size() != n) {
        fail("grain arrays of different lengths");
    }
    for (std::size_t i = 0; i < n; ++i) {
        const std::string grain = "grain " + std::to_string(i) + ": ";
        if (!(g.diameter[i] > 0.0) || !std::isfinite(g.diameter[i])) {
            fail(grain + "diameter must be > 0");
        }
        if (!(g.density[i] > 0.0) || !std::isfinite(g.density[i])) {
            fail(grain + "density must be > 0");
        }
        if (!(g.mass[i] > 0.0) || !std::isfinite(g.mass[i]) || !(g.inertia[i] > 0.0) ||
            !std::isfinite(g.inertia[i])) {
            fail(grain + "mass and moment of inertia must be finite and > 0");
        }
        if (!finite<D>(s.position[i]) || !finite<D>(s.velocity[i])) {
            fail(grain + "position and velocity must be finite");
        }
    }
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        const Wall<D>& wall = scene.walls[w];
        const std::string name = "wall " + std::to_string(w) + ": ";
        if (!finite<D>(wall.point) || !finite<D>(wall.velocity)) {
            fail(name + "point and velocity must be finite");
        }
        if (std::abs(wall.normal.norm() - 1.0) > 1e-12) {
            fail(name + "normal must be a unit vector");
        }
    }
    validate_boundary(scene);
    const LawParameters& law = scene.law;
    if (law.friction < 0.0 || !std::isfinite(law.friction)) {
        fail("law.friction must be >= 0");
    }
    if (!(law.restitution >= 0.0 && law.restitution <= 1.0)) {
        fail("law.restitution must be in [0, 1]");
    }
    if (!(law.tangential_restitution >= -1.0 && law.tangential_restitution <= 1.0)) {
        fail("law.tangential_restitution must be in [-1, 1]");
    }
    if (law.kn < 0.0 || !std::isfinite(law.kn)) {
        fail("law.kn must be > 0");
    }
    if (!(law.poisson_ratio > 0.0 && law.poisson_ratio < 0.5)) {
        fail("law.poisson_ratio must be in (0, 0.5)");
    }
    if (scene.box.defined) {
        for (int a = 0; a < D; ++a) {
            if (!(scene.box.upper[a] > scene.box.lower[a])) {
                fail("box: upper must exceed lower on every axis");
            }
        }
    }
}

template void add_grain<2>(Scene<2>&, const Vec<2>&, const Vec<2>&, double, double, const Spin<2>&,
                           const Orientation<2>&, bool);
template void add_grain<3>(Scene<3>&, const Vec<3>&, const Vec<3>&, double, double, const Spin<3>&,
                           const Orientation<3>&, bool);
template <int D>
std::size_t add_body(Scene<D>& scene, const Body<D>& body) {
    scene.bodies.push_back(body);
    return scene.bodies.size() - 1;
}

template std::size_t add_body<2>(Scene<2>&, const Body<2>&);
template std::size_t add_body<3>(Scene<3>&, const Body<3>&);
template double default_skin<2>(const Scene<2>&);
template double default_skin<3>(const Scene<3>&);
template void validate<2>(const Scene<2>&);
template void validate<3>(const Scene<3>&);

} // namespace grains
