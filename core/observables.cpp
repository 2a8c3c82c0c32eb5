#include "core/observables.hpp"

namespace grains {

template <int D>
std::vector<std::string> common_series_names() {
    std::vector<std::string> names = {"kinetic_energy",    "translational_energy",
                                      "rotational_energy", "gravitational_energy",
                                      "momentum_x",        "momentum_y"};
    if constexpr (D == 3) {
        names.push_back("momentum_z");
    }
    return names;
}

template <int D>
void common_series_values(const Scene<D>& scene, const State<D>& state, std::span<double> out) {
    double translational = 0.0;
    double rotational = 0.0;
    double gravitational = 0.0;
    Vec<D> momentum = Vec<D>::Zero();
    // The lengths of the cell now (a [cell] may deform), of the box otherwise.
    const Vec<D> L = scene.cell.defined ? state.cell.length() : scene.box.length();
    for (std::size_t i = 0; i < state.size(); ++i) {
        if (scene.boundary_grain(i)) {
            continue;
        }
        const double m = scene.grains.mass[i];
        translational += 0.5 * m * state.velocity[i].squaredNorm();
        rotational += 0.5 * scene.grains.inertia[i] * squared_norm(state.angular_velocity[i]);
        Vec<D> unwrapped = state.position[i];
        for (int a = 0; a < D; ++a) {
            if (scene.box.periodic[a]) {
                unwrapped[a] += static_cast<double>(state.image[i][a]) * L[a];
            }
        }
        gravitational -= m * scene.gravity.dot(unwrapped);
        momentum += m * state.velocity[i];
    }
    out[0] = translational + rotational;
    out[1] = translational;
    out[2] = rotational;
    out[3] = gravitational;
    for (int a = 0; a < D; ++a) {
        out[4 + a] = momentum[a];
    }
}

template <int D>
double kinetic_energy(const Scene<D>& scene, const State<D>& state) {
    std::vector<double> values(common_series_names<D>().size());
    common_series_values<D>(scene, state, values);
    return values[0];
}

template std::vector<std::string> common_series_names<2>();
template std::vector<std::string> common_series_names<3>();
template void common_series_values<2>(const Scene<2>&, const State<2>&, std::span<double>);
template void common_series_values<3>(const Scene<3>&, const State<3>&, std::span<double>);
template double kinetic_energy<2>(const Scene<2>&, const State<2>&);
template double kinetic_energy<3>(const Scene<3>&, const State<3>&);

} // namespace grains
