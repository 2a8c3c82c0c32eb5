#include "core/boundary_motion.hpp"

#include <algorithm>
#include <cmath>

namespace grains {

namespace {

const char* axis_suffix(int a) {
    return a == 0 ? "_x" : a == 1 ? "_y" : "_z";
}

} // namespace

template <int D>
BoundaryMotion<D>::BoundaryMotion(const Scene<D>& scene)
    : scene_(scene), wall_anchor_(scene.walls.size(), Vec<D>::Zero()),
      body_anchor_(scene.bodies.size(), Vec<D>::Zero()) {
    const std::size_t n = scene.grain_count();
    const std::size_t b_count = scene.bodies.size();
    body_first_.assign(b_count + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t b = scene.grains.body.empty() ? -1 : scene.grains.body[i];
        if (b >= 0) {
            ++body_first_[static_cast<std::size_t>(b) + 1];
        }
    }
    for (std::size_t b = 0; b < b_count; ++b) {
        body_first_[b + 1] += body_first_[b];
    }
    body_grains_.resize(body_first_[b_count]);
    std::vector<std::uint32_t> cursor(body_first_.begin(), body_first_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t b = scene.grains.body.empty() ? -1 : scene.grains.body[i];
        if (b >= 0) {
            body_grains_[cursor[static_cast<std::size_t>(b)]++] = static_cast<std::uint32_t>(i);
        }
    }
    arm_.assign(n, Vec<D>::Zero());
    for (std::size_t b = 0; b < b_count; ++b) {
        Vec<D> centre = Vec<D>::Zero();
        for (const std::uint32_t i : grains_of(b)) {
            centre += scene.initial.position[i];
        }
        centre /= static_cast<double>(grains_of(b).size());
        for (const std::uint32_t i : grains_of(b)) {
            arm_[i] = scene.initial.position[i] - centre;
        }
        any_load_control_ = any_load_control_ || scene.bodies[b].any_force_axis();
    }
    for (const Wall<D>& w : scene.walls) {
        any_load_control_ = any_load_control_ || w.load_controlled();
    }
}

template <int D>
Vec<D> BoundaryMotion<D>::imposed_wall_point(std::size_t w, double t) const {
    const Wall<D>& wall = scene_.walls[w];
    return wall.point + imposed_wall_velocity(w) * t + wall_anchor_[w];
}

template <int D>
Vec<D> BoundaryMotion<D>::imposed_wall_velocity(std::size_t w) const {
    const Wall<D>& wall = scene_.walls[w];
    if (!wall.load_controlled()) {
        return wall.velocity;
    }
    return wall.velocity - wall.velocity.dot(wall.normal) * wall.normal;
}

template <int D>
Vec<D> BoundaryMotion<D>::imposed_body_displacement(std::size_t b, double t) const {
    const Body<D>& body = scene_.bodies[b];
    Vec<D> x = body.velocity.displacement(t) + body_anchor_[b];
    for (int a = 0; a < D; ++a) {
        if (body.control[a] == AxisControl::force) {
            x[a] = 0.0;
        }
    }
    return x;
}

template <int D>
void BoundaryMotion<D>::resume(State<D>& state) {
    const double t = state.time;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        wall_anchor_[w] = Vec<D>::Zero();
        // The imposed part only: a load-controlled wall's normal position is its own state.
        const Vec<D> imposed = imposed_wall_point(w, t);
        Vec<D> gap = state.wall_point[w] - imposed;
        if (scene_.walls[w].load_controlled()) {
            const Vec<D>& n = scene_.walls[w].normal;
            gap -= gap.dot(n) * n;
        }
        wall_anchor_[w] = gap;
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        body_anchor_[b] = Vec<D>::Zero();
        body_anchor_[b] = state.body_displacement[b] - imposed_body_displacement(b, t);
        for (int a = 0; a < D; ++a) {
            if (scene_.bodies[b].control[a] == AxisControl::force) {
                body_anchor_[b][a] = 0.0;
            }
        }
    }
    Cell<D>& cell = state.cell;
    if (scene_.cell.defined) {
        for (int a = 0; a < D; ++a) {
            if (scene_.cell.control[a] != CellControl::stress) {
                cell.length_rate[a] =
                    scene_.cell.strain_rate[a] * (scene_.box.upper[a] - scene_.box.lower[a]);
            }
        }
        cell.shear_rate = scene_.cell.shear_rate;
    }
}

template <int D>
Vec<D> BoundaryMotion<D>::imposed_body_velocity(std::size_t b, double t) const {
    const Body<D>& body = scene_.bodies[b];
    Vec<D> v = body.velocity.at(t);
    for (int a = 0; a < D; ++a) {
        if (body.control[a] == AxisControl::force) {
            v[a] = 0.0;
        }
    }
    return v;
}

template <int D>
void BoundaryMotion<D>::set_stress_rates(Cell<D>& cell, const Vec<D>& normal_stress) const {
    const CellDrive<D>& drive = scene_.cell;
    cell.measured_stress = normal_stress;
    for (int a = 0; a < D; ++a) {
        if (drive.control[a] != CellControl::stress) {
            continue;
        }
        double rate = (normal_stress[a] - drive.stress[a]) / drive.stress_viscosity;
        if (drive.max_strain_rate > 0.0) {
            rate = std::clamp(rate, -drive.max_strain_rate, drive.max_strain_rate);
        }
        cell.length_rate[a] = rate * (cell.upper[a] - cell.lower[a]);
    }
}

template <int D>
void BoundaryMotion<D>::advance_cell(Cell<D>& cell, double dt) const {
    const double before = cell.upper[1] - cell.lower[1];
    const Vec<D> c = cell.centre();
    for (int a = 0; a < D; ++a) {
        if (cell.length_rate[a] != 0.0) {
            const double half = 0.5 * (cell.upper[a] - cell.lower[a] + cell.length_rate[a] * dt);
            cell.lower[a] = c[a] - half;
            cell.upper[a] = c[a] + half;
        }
    }
    if (cell.shear_rate != 0.0) {
        const double L0 = cell.upper[0] - cell.lower[0];
        const double mean_height = 0.5 * (before + (cell.upper[1] - cell.lower[1]));
        cell.shear_offset += cell.shear_rate * mean_height * dt;
        while (cell.shear_offset >= 0.5 * L0) {
            cell.shear_offset -= L0;
            ++cell.shear_wraps;
        }
        while (cell.shear_offset < -0.5 * L0) {
            cell.shear_offset += L0;
            --cell.shear_wraps;
        }
    }
}

template <int D>
void BoundaryMotion<D>::start(State<D>& state) const {
    Cell<D>& cell = state.cell;
    cell.lower = scene_.box.lower;
    cell.upper = scene_.box.upper;
    cell.periodic = scene_.box.periodic;
    cell.length_rate = scene_.cell.defined
                           ? Vec<D>(scene_.cell.strain_rate.cwiseProduct(cell.upper - cell.lower))
                           : Vec<D>::Zero();
    cell.measured_stress = scene_.cell.stress;
    cell.shear_rate = scene_.cell.defined ? scene_.cell.shear_rate : 0.0;
    cell.shear_offset = 0.0;
    cell.shear_wraps = 0;
    if (scene_.cell.initial_mean_flow) {
        for (std::size_t i = 0; i < state.size(); ++i) {
            if (!scene_.boundary_grain(i)) {
                state.velocity[i] += cell.affine_velocity(state.position[i]);
            }
        }
    }
    const std::size_t walls = scene_.walls.size();
    const std::size_t bodies = scene_.bodies.size();
    state.wall_point.resize(walls);
    state.wall_velocity.assign(walls, Vec<D>::Zero());
    state.wall_force.assign(walls, Vec<D>::Zero());
    for (std::size_t w = 0; w < walls; ++w) {
        const Wall<D>& wall = scene_.walls[w];
        state.wall_point[w] = wall.point;
        state.wall_velocity[w] = imposed_wall_velocity(w);
        if (wall.load_controlled()) {
            const LoadResponse r = wall.response();
            const double vn =
                r.servo() ? r.external / r.servo_gain : wall.velocity.dot(wall.normal);
            state.wall_velocity[w] += vn * wall.normal;
        }
    }
    state.body_displacement.assign(bodies, Vec<D>::Zero());
    state.body_velocity.assign(bodies, Vec<D>::Zero());
    state.body_force.assign(bodies, Vec<D>::Zero());
    state.body_torque.assign(bodies, zero_spin<D>());
    for (std::size_t b = 0; b < bodies; ++b) {
        const Body<D>& body = scene_.bodies[b];
        Vec<D> v = body.velocity.at(0.0);
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::force && body.servo_gain > 0.0) {
                v[a] = body.force[a] / body.servo_gain;
            }
        }
        state.body_velocity[b] = v;
        for (const std::uint32_t i : grains_of(b)) {
            state.velocity[i] = v;
            state.angular_velocity[i] = zero_spin<D>();
        }
    }
}

template <int D>
void BoundaryMotion<D>::body_loads(std::span<const Vec<D>> grain_force,
                                   std::span<const Spin<D>> grain_torque, State<D>& state) const {
    for (std::size_t b = 0; b < bodies(); ++b) {
        Vec<D> f = Vec<D>::Zero();
        Spin<D> t = zero_spin<D>();
        for (const std::uint32_t i : grains_of(b)) {
            f += grain_force[i];
            t += cross(arm_[i], grain_force[i]) + grain_torque[i];
        }
        state.body_force[b] = f;
        state.body_torque[b] = t;
    }
}

template <int D>
std::vector<std::string> boundary_series_names(const Scene<D>& scene) {
    std::vector<std::string> names;
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        const std::string p = "wall_" + std::to_string(w);
        names.push_back(p + "_displacement");
        names.push_back(p + "_load");
        for (int a = 0; a < D; ++a) {
            names.push_back(p + "_force" + axis_suffix(a));
        }
    }
    for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
        const std::string p = "body_" + std::to_string(b);
        for (const char* what : {"_displacement", "_velocity", "_force"}) {
            for (int a = 0; a < D; ++a) {
                names.push_back(p + what + axis_suffix(a));
            }
        }
        if constexpr (D == 2) {
            names.push_back(p + "_torque");
        } else {
            for (int a = 0; a < 3; ++a) {
                names.push_back(p + "_torque" + axis_suffix(a));
            }
        }
    }
    if (scene.cell.defined) {
        for (const char* what : {"cell_length", "cell_strain_rate", "cell_stress"}) {
            for (int a = 0; a < D; ++a) {
                names.push_back(std::string(what) + axis_suffix(a));
            }
        }
        names.push_back("cell_shear_displacement");
        names.push_back("peculiar_kinetic_energy");
        names.push_back("granular_temperature");
    }
    return names;
}

template <int D>
std::vector<std::string> BoundaryMotion<D>::series_names() const {
    return boundary_series_names(scene_);
}

template <int D>
void BoundaryMotion<D>::series_values(const State<D>& state, std::span<double> out) const {
    std::size_t k = 0;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Vec<D>& n = scene_.walls[w].normal;
        out[k++] = (state.wall_point[w] - scene_.walls[w].point).dot(n);
        out[k++] = -state.wall_force[w].dot(n);
        for (int a = 0; a < D; ++a) {
            out[k++] = state.wall_force[w][a];
        }
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        for (const auto* v :
             {&state.body_displacement[b], &state.body_velocity[b], &state.body_force[b]}) {
            for (int a = 0; a < D; ++a) {
                out[k++] = (*v)[a];
            }
        }
        if constexpr (D == 2) {
            out[k++] = state.body_torque[b];
        } else {
            for (int a = 0; a < 3; ++a) {
                out[k++] = state.body_torque[b][a];
            }
        }
    }
    if (scene_.cell.defined) {
        const Cell<D>& c = state.cell;
        for (const Vec<D>& v : {c.length(), c.strain_rate(), c.measured_stress}) {
            for (int a = 0; a < D; ++a) {
                out[k++] = v[a];
            }
        }
        out[k++] = c.shear_offset + static_cast<double>(c.shear_wraps) * c.length()[0];
        // Σ m |v − u(x)|²/2 over the free grains (translation), and T = Σ m |v − u|² / (D n).
        double twice = 0.0;
        std::size_t free = 0;
        for (std::size_t i = 0; i < state.size(); ++i) {
            if (!scene_.boundary_grain(i)) {
                twice += scene_.grains.mass[i] *
                         (state.velocity[i] - c.affine_velocity(state.position[i])).squaredNorm();
                ++free;
            }
        }
        out[k++] = 0.5 * twice;
        out[k++] = free > 0 ? twice / (D * static_cast<double>(free)) : 0.0;
    }
}

template class BoundaryMotion<2>;
template class BoundaryMotion<3>;
template std::vector<std::string> boundary_series_names<2>(const Scene<2>&);
template std::vector<std::string> boundary_series_names<3>(const Scene<3>&);

} // namespace grains
