#pragma once
// Measurements<D>: the quantities of the seed's experiments (PHYSICS.md §3–4), computed at every
// output instant from the state and the contacts the method reports (FrameContacts: md's forces,
// cd's percussions over Δt, ed's impulses over the output interval), by this one code for every
// method. Equations, conventions and sources: docs/theory/measurements.md.
//
// Region. A slab along the gradient axis g ([measure] axis; automatic: 1 under Lees–Edwards
// shear, else the axis of the flat walls' normals, else the axis of gravity, else D − 1) between
// lower and upper: the cell's faces on a periodic axis; elsewhere the flat walls facing the
// grains (normal ±e_g), or the extent of the free grains (rough walls, a free surface), moved in
// by excluded_layers mean diameters on each side. Across g the region spans the periodic length,
// the walls, or the free grains' extent. Its volume V is the product of the spans.
//
// Per instant (series, docs/output.md):
//   σ = σ_c + σ_k, σ_c = (1/V) Σ_c w_c f_c ⊗ ℓ_c, σ_k = (1/V) Σ_{i ∈ V} m_i δv_i ⊗ δv_i;
//     f_c the force of i on j, ℓ_c its branch (r_i + r_j + g) n (a wall: the arm (r_i + g) n),
//     w_c the fraction of the branch inside the slab, δv the velocity less the mean flow;
//   pressure tr σ / D, normal stress σ_gg, shear stress (σ_fg + σ_gf)/2 (f the flow axis),
//   effective friction μ* = |S|/σ_gg, principal stresses (descending) and q = σ_I − σ_III;
//   solid fraction, coordination z* (non-rattlers) and z, rattler fraction, mobilisation,
//   fabric ⟨n ⊗ n⟩ and ⟨n_a⁴⟩, shear rate, inertial number, velocity fluctuation, κ, η.
// Profiles (layer_thickness > 0): N layers dividing [lower, upper] before the exclusion, N fixed
// at t = 0; per layer Φ, mean velocity, δv, σ and I, averaged over the output interval: the
// mean of the states the method samples inside it (profile_every) and of the output instant.
//
// Cost: O(n + m) per instant, with buffers kept between instants.
#include "core/frame_contacts.hpp"
#include "core/profiles.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace grains {

// The slab the measurements average over.
template <int D>
struct MeasureRegion {
    int axis = D - 1;
    Vec<D> lower = Vec<D>::Zero();
    Vec<D> upper = Vec<D>::Zero();
    bool periodic_axis = false; // the gradient axis is periodic: the slab is the whole cell
    double volume() const { return (upper - lower).prod(); }
    bool empty() const { return !(upper[axis] > lower[axis]); }
};

template <int D>
class Measurements {
  public:
    // Throws SceneError for settings the scene cannot honour (an axis with no span, layers thinner
    // than a thousandth of a diameter).
    explicit Measurements(const Scene<D>& scene);
    ~Measurements();
    Measurements(const Measurements&) = delete;
    Measurements& operator=(const Measurements&) = delete;

    // The series, in the order measure() fills them; tensors are D² consecutive components
    // (xx, xy, …), named stress_xx, … (tensor_series() lists them).
    std::vector<std::string> series_names() const;
    // The tensor-valued series: name and index of its first component in series_names().
    struct TensorSeries {
        std::string name;
        std::size_t first = 0;
    };
    std::vector<TensorSeries> tensor_series() const;

    int axis() const { return axis_; }
    bool has_profiles() const { return layers_ > 0; }
    std::size_t layer_count() const { return layers_; }

    // Measures the state with the contacts the method reported for it (the run loop calls this
    // at every output instant, after method.contacts). out has series_names().size() values.
    // The profiles are the mean of the samples since the last measure() and of this instant.
    void measure(const State<D>& state, const FrameContacts<D>& contacts, std::span<double> out);
    // Adds the profiles of a state inside the output interval (a step the method samples,
    // Method::set_step_sampler) to the interval's mean, which the next measure() completes and
    // writes. The stress of contacts that are interval means (FrameContacts::interval_mean)
    // is taken at the output instant alone. No profiles: nothing to do.
    void sample(const State<D>& state, const FrameContacts<D>& contacts);
    // Samples added since the last measure().
    std::size_t interval_samples() const { return sum_.samples; }
    // The region and profiles of the last measure().
    const MeasureRegion<D>& region() const { return region_; }
    const Profiles<D>& profiles() const { return profiles_; }

  private:
    // The series (series = true, into out) and the profiles of one state, I excepted; false
    // when there is nothing to measure (no free grain, a region with no extent).
    bool measure_state(const State<D>& state, const FrameContacts<D>& contacts,
                       std::span<double> out, bool series);
    // I of each layer from the profiles' mean velocity and stress.
    void profile_inertial_numbers(const State<D>& state);
    double inertial(double shear_rate, double normal_stress) const;
    MeasureRegion<D> find_region(const State<D>& state) const;
    void mean_flow(const State<D>& state, double lower, double upper, std::size_t layers);
    Vec<D> flow_of(const State<D>& state, std::size_t i) const;
    void coordination(const FrameContacts<D>& contacts, const State<D>& state);

    const Scene<D>& scene_;
    int axis_ = D - 1;
    int flow_axis_ = 0;
    double mean_diameter_ = 0.0;
    double mean_mass_ = 0.0;
    std::size_t layers_ = 0;
    std::size_t free_grains_ = 0;

    MeasureRegion<D> region_;
    Profiles<D> profiles_;
    // The layers' kinetic and contact stresses of the last state measured.
    std::vector<Tensor<D>> layer_kinetic_, layer_contact_;
    // Sums of the samples of the interval (sample()); occupied: samples with grains in the layer.
    struct ProfileSum {
        std::size_t samples = 0;
        double lower = 0.0, upper = 0.0;
        std::vector<double> solid_fraction, velocity_fluctuation;
        std::vector<Vec<D>> velocity;
        std::vector<std::size_t> occupied;
        std::vector<Tensor<D>> kinetic, contact;
    } sum_;
    // The mean flow the velocity fluctuations are taken from: the cell's affine field, the
    // region's mean velocity, or layer means (flow_layers_ layers over [flow_lower_, flow_upper_)).
    enum class Flow { affine, uniform, layers } flow_ = Flow::uniform;
    Vec<D> uniform_flow_ = Vec<D>::Zero();
    std::vector<Vec<D>> layer_flow_;
    std::vector<double> layer_mass_;
    double flow_lower_ = 0.0;
    double flow_upper_ = 0.0;

    // Coordination: the frame's contacts as a network (core/frame_network.hpp) and its rattler
    // analysis (core/packing_measures.hpp), reused; kept out of this header, which the run loop
    // and the tests include, with the Boost.Graph headers behind them.
    std::vector<std::uint8_t> boundary_; // (n) boundary grains
    struct Network;
    std::unique_ptr<Network> network_;
    std::vector<std::uint32_t> contacts_of_; // (n) force-bearing contacts of each grain
    double z_ = 0.0, z_star_ = 0.0, rattler_fraction_ = 0.0;
};

extern template class Measurements<2>;
extern template class Measurements<3>;

} // namespace grains
