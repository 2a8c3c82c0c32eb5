#include "core/measurements.hpp"

#include "core/contact_geometry.hpp"
#include "core/errors.hpp"
#include "core/frame_network.hpp"
#include "core/number_text.hpp"
#include "core/packing_measures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace grains {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr char axis_letter[3] = {'x', 'y', 'z'};
constexpr std::size_t max_layers = 100000;

// Calls f(k, fraction) for the layers k ∈ [0, N) of the grid [lower, lower + N h) that the
// segment [a, b] of the gradient axis crosses, with the fraction of the segment in each; a
// point (a = b) is wholly in its layer. On a periodic grid (period N h) layers wrap; elsewhere
// the parts outside the grid are dropped.
template <class F>
void for_segment_layers(double a, double b, double lower, double h, std::size_t N, bool periodic,
                        F&& f) {
    if (a > b) {
        std::swap(a, b);
    }
    const double u = (a - lower) / h, w = (b - lower) / h;
    // A branch this far from the layers (a run about to diverge) has no part in them, and its
    // layer index would not fit an integer.
    const double far = 1e15;
    if (!(std::abs(u) < far && std::abs(w) < far)) {
        return;
    }
    const auto n = static_cast<long long>(N);
    auto layer = [&](long long k) -> long long {
        if (periodic) {
            return ((k % n) + n) % n;
        }
        return k >= 0 && k < n ? k : -1;
    };
    if (!(w > u)) {
        const long long k = layer(static_cast<long long>(std::floor(u)));
        if (k >= 0) {
            f(static_cast<std::size_t>(k), 1.0);
        }
        return;
    }
    const auto first = static_cast<long long>(std::floor(u));
    const auto last = static_cast<long long>(std::floor(w));
    for (long long k = first; k <= last; ++k) {
        const double overlap =
            std::min(w, static_cast<double>(k + 1)) - std::max(u, static_cast<double>(k));
        const long long q = layer(k);
        if (overlap > 0.0 && q >= 0) {
            f(static_cast<std::size_t>(q), overlap / (w - u));
        }
    }
}

// The layer of N, each h thick from `lower`, that holds coordinate y; a centre past either end
// (a grain overlapping a wall, or a layer grid of a bounded gap) counts in the end layer.
std::size_t layer_of(double y, double lower, double h, std::size_t N) {
    return static_cast<std::size_t>(
        std::clamp(std::floor((y - lower) / h), 0.0, static_cast<double>(N - 1)));
}

// Fraction of the segment [a, b] inside [lower, upper).
double segment_fraction(double a, double b, double lower, double upper) {
    if (a > b) {
        std::swap(a, b);
    }
    if (!(b > a)) {
        return a >= lower && a < upper ? 1.0 : 0.0;
    }
    return std::max(0.0, std::min(b, upper) - std::max(a, lower)) / (b - a);
}

// Eigenvalues of the symmetric part of s, ascending, in closed form: in 2D the roots of the
// characteristic quadratic; in 3D the trigonometric solution of the cubic (Smith, Commun. ACM 4
// (1961) 168): with q = tr/3, p² = Σ (s − q I)²_ij / 6 and r = det((s − q I)/p)/2, the roots are
// q + 2p cos(φ + 2πk/3), φ = acos(r)/3 — exact to round-off relative to the largest |σ|, and a
// fraction of the compile time of an iterative eigensolver.
template <int D>
Vec<D> symmetric_eigenvalues(const Tensor<D>& t) {
    const Tensor<D> s = 0.5 * (t + t.transpose());
    Vec<D> lambda;
    if constexpr (D == 2) {
        const double mean = 0.5 * (s(0, 0) + s(1, 1));
        const double radius = std::hypot(0.5 * (s(0, 0) - s(1, 1)), s(0, 1));
        lambda << mean - radius, mean + radius;
    } else {
        const double off = s(0, 1) * s(0, 1) + s(0, 2) * s(0, 2) + s(1, 2) * s(1, 2);
        const double q = s.trace() / 3.0;
        const Tensor<D> c = s - q * Tensor<D>::Identity();
        const double p = std::sqrt(
            (c(0, 0) * c(0, 0) + c(1, 1) * c(1, 1) + c(2, 2) * c(2, 2) + 2.0 * off) / 6.0);
        if (p == 0.0) {
            lambda.setConstant(q);
            return lambda;
        }
        const double r = std::clamp((c / p).determinant() / 2.0, -1.0, 1.0);
        const double phi = std::acos(r) / 3.0;
        const double largest = q + 2.0 * p * std::cos(phi);
        const double smallest = q + 2.0 * p * std::cos(phi + 2.0 * std::numbers::pi / 3.0);
        lambda << smallest, 3.0 * q - largest - smallest, largest;
    }
    return lambda;
}

} // namespace

template <int D>
struct Measurements<D>::Network {
    FrameNetwork<D> frame;
    RattlerAnalysis rattlers;
};

template <int D>
Measurements<D>::~Measurements() = default;

template <int D>
Measurements<D>::Measurements(const Scene<D>& scene)
    : scene_(scene), network_(std::make_unique<Network>()) {
    const MeasureSettings& settings = scene.measure;
    if (settings.axis >= 0) {
        axis_ = settings.axis;
    } else if (scene.cell.defined && scene.cell.shear_rate != 0.0) {
        axis_ = 1;
    } else {
        axis_ = -1;
        for (const Wall<D>& w : scene.walls) {
            for (int a = 0; a < D && axis_ < 0; ++a) {
                if (std::abs(w.normal[a]) > 1.0 - 1e-12) {
                    axis_ = a;
                }
            }
        }
        if (axis_ < 0 && scene.gravity != Vec<D>::Zero()) {
            scene.gravity.cwiseAbs().maxCoeff(&axis_);
        }
        if (axis_ < 0) {
            axis_ = D - 1;
        }
    }
    flow_axis_ = axis_ == 0 ? 1 : 0;

    double d = 0.0, m = 0.0;
    boundary_.assign(scene.grain_count(), 0);
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        boundary_[i] = scene.boundary_grain(i) ? 1 : 0;
        if (!scene.boundary_grain(i)) {
            d += scene.grains.diameter[i];
            m += scene.grains.mass[i];
            ++free_grains_;
        }
    }
    mean_diameter_ = free_grains_ > 0 ? d / static_cast<double>(free_grains_) : 0.0;
    mean_mass_ = free_grains_ > 0 ? m / static_cast<double>(free_grains_) : 0.0;

    if (settings.layer_thickness > 0.0) {
        if (!(settings.layer_thickness >= 1e-3 * mean_diameter_)) {
            throw SceneError("[measure] layer_thickness = " + six_digits(settings.layer_thickness) +
                             " is below a thousandth of the mean diameter (" +
                             six_digits(mean_diameter_) + ")");
        }
        State<D> initial = scene.initial;
        initial.cell.lower = scene.box.lower;
        initial.cell.upper = scene.box.upper;
        initial.cell.periodic = scene.box.defined ? scene.box.periodic : std::array<bool, D>{};
        initial.wall_point.resize(scene.walls.size());
        for (std::size_t w = 0; w < scene.walls.size(); ++w) {
            initial.wall_point[w] = scene.walls[w].point;
        }
        const MeasureRegion<D> r = find_region(initial);
        const double span = r.upper[axis_] - r.lower[axis_];
        const double layers = std::max(1.0, std::round(span / settings.layer_thickness));
        if (!(layers <= static_cast<double>(max_layers))) {
            throw SceneError("[measure] layer_thickness = " + six_digits(settings.layer_thickness) +
                             " gives " + six_digits(layers) + " layers across " + six_digits(span) +
                             ": at most " + std::to_string(max_layers) + " are allowed");
        }
        layers_ = static_cast<std::size_t>(layers);
    }
}

template <int D>
std::vector<std::string> Measurements<D>::series_names() const {
    std::vector<std::string> names;
    auto tensor = [&](const std::string& name) {
        for (int a = 0; a < D; ++a) {
            for (int b = 0; b < D; ++b) {
                names.push_back(name + "_" + axis_letter[a] + axis_letter[b]);
            }
        }
    };
    tensor("stress");
    tensor("stress_contact");
    tensor("stress_kinetic");
    for (const char* s :
         {"pressure", "normal_stress", "shear_stress", "deviator_stress", "effective_friction"}) {
        names.emplace_back(s);
    }
    for (int k = 1; k <= D; ++k) {
        names.push_back("principal_stress_" + std::to_string(k));
    }
    for (const char* s : {"solid_fraction", "region_volume", "coordination",
                          "coordination_with_rattlers", "rattler_fraction", "mobilisation"}) {
        names.emplace_back(s);
    }
    tensor("fabric");
    for (int a = 0; a < D; ++a) {
        names.push_back(std::string("fabric_moment4_") + axis_letter[a]);
    }
    for (const char* s : {"shear_rate", "inertial_number", "velocity_fluctuation",
                          "stiffness_number", "cohesion_number"}) {
        names.emplace_back(s);
    }
    return names;
}

template <int D>
std::vector<typename Measurements<D>::TensorSeries> Measurements<D>::tensor_series() const {
    const std::vector<std::string> names = series_names();
    std::vector<TensorSeries> out;
    for (const char* t : {"stress", "stress_contact", "stress_kinetic", "fabric"}) {
        const std::string first = std::string(t) + "_xx";
        const auto at = std::find(names.begin(), names.end(), first);
        out.push_back({t, static_cast<std::size_t>(at - names.begin())});
    }
    return out;
}

template <int D>
MeasureRegion<D> Measurements<D>::find_region(const State<D>& state) const {
    MeasureRegion<D> region;
    region.axis = axis_;
    const std::size_t n = scene_.grain_count();
    const bool any_free = free_grains_ > 0;
    for (int a = 0; a < D; ++a) {
        if (state.cell.periodic[a]) {
            region.lower[a] = state.cell.lower[a];
            region.upper[a] = state.cell.upper[a];
            continue;
        }
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        double lowest = lo, highest = hi; // of the centres
        for (std::size_t i = 0; i < n; ++i) {
            if (any_free && scene_.boundary_grain(i)) {
                continue;
            }
            const double r = 0.5 * scene_.grains.diameter[i];
            const double x = state.position[i][a];
            lo = std::min(lo, x - r);
            hi = std::max(hi, x + r);
            lowest = std::min(lowest, x);
            highest = std::max(highest, x);
        }
        // Flat walls facing the grains (every free centre on the side the normal points to)
        // bound the region where they are; rough walls and free surfaces leave it at the
        // grains' extent.
        double wall_lo = -std::numeric_limits<double>::infinity(), wall_hi = -wall_lo;
        for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
            const double na = scene_.walls[w].normal[a];
            if (std::abs(na) > 1.0 - 1e-12) {
                const double plane = state.wall_point[w][a];
                if (na > 0.0 && plane <= lowest) {
                    wall_lo = std::max(wall_lo, plane);
                } else if (na < 0.0 && plane >= highest) {
                    wall_hi = std::min(wall_hi, plane);
                }
            }
        }
        region.lower[a] = std::isfinite(wall_lo) ? wall_lo : lo;
        region.upper[a] = std::isfinite(wall_hi) ? wall_hi : hi;
    }
    region.periodic_axis = state.cell.periodic[axis_];
    return region;
}

template <int D>
Vec<D> Measurements<D>::flow_of(const State<D>& state, std::size_t i) const {
    switch (flow_) {
    case Flow::affine:
        return state.cell.affine_velocity(state.position[i]) + uniform_flow_;
    case Flow::uniform:
        return uniform_flow_;
    case Flow::layers: {
        const std::size_t N = layer_flow_.size();
        const double h = (flow_upper_ - flow_lower_) / static_cast<double>(N);
        return layer_flow_[layer_of(state.position[i][axis_], flow_lower_, h, N)];
    }
    }
    return Vec<D>::Zero();
}

// The mean flow: the cell's affine field (with the grains' mean velocity about it) when the cell
// moves; the mean velocity of the region's free grains in a periodic cell at rest; layer means
// across a bounded gap (walls driving a shear, a flow down an incline), over `layers` layers of
// [lower, upper).
template <int D>
void Measurements<D>::mean_flow(const State<D>& state, double lower, double upper,
                                std::size_t layers) {
    const Cell<D>& cell = state.cell;
    const std::size_t n = scene_.grain_count();
    if (cell.sheared() || cell.length_rate != Vec<D>::Zero()) {
        // The affine field plus the grains' mean velocity relative to it: a periodic cell has
        // no wall to hold the assembly, whose centre of mass may drift (a Lees–Edwards cell
        // turns a drift across the gradient axis into a mean velocity along the flow growing
        // as γ̇ w t, wraps adding ±γ̇ L_1 more often through one face); δv is about the flow.
        flow_ = Flow::affine;
        Vec<D> p = Vec<D>::Zero();
        double mass = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!scene_.boundary_grain(i)) {
                p += scene_.grains.mass[i] *
                     (state.velocity[i] - cell.affine_velocity(state.position[i]));
                mass += scene_.grains.mass[i];
            }
        }
        uniform_flow_ = mass > 0.0 ? Vec<D>(p / mass) : Vec<D>::Zero();
        return;
    }
    const int g = axis_;
    if (region_.periodic_axis) {
        flow_ = Flow::uniform;
        Vec<D> p = Vec<D>::Zero();
        double mass = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!scene_.boundary_grain(i)) {
                p += scene_.grains.mass[i] * state.velocity[i];
                mass += scene_.grains.mass[i];
            }
        }
        uniform_flow_ = mass > 0.0 ? Vec<D>(p / mass) : Vec<D>::Zero();
        return;
    }
    flow_ = Flow::layers;
    flow_lower_ = lower;
    flow_upper_ = upper;
    layer_flow_.assign(layers, Vec<D>::Zero());
    layer_mass_.assign(layers, 0.0);
    const double h = (upper - lower) / static_cast<double>(layers);
    for (std::size_t i = 0; i < n; ++i) {
        if (scene_.boundary_grain(i)) {
            continue;
        }
        const std::size_t k = layer_of(state.position[i][g], lower, h, layers);
        layer_flow_[k] += scene_.grains.mass[i] * state.velocity[i];
        layer_mass_[k] += scene_.grains.mass[i];
    }
    for (std::size_t k = 0; k < layers; ++k) {
        if (layer_mass_[k] > 0.0) {
            layer_flow_[k] /= layer_mass_[k];
        }
    }
}

// z*, z and the rattler fraction of the region's free grains (core/packing_measures.hpp, with
// boundary grains as walls: core/frame_network.hpp).
template <int D>
void Measurements<D>::coordination(const FrameContacts<D>& contacts, const State<D>& state) {
    const std::size_t n = scene_.grain_count();
    FrameNetwork<D>& frame = network_->frame;
    RattlerAnalysis& analysis = network_->rattlers;
    build_frame_network<D>(contacts, n, boundary_, scene_.walls.size(),
                           scene_.measure.force_threshold, frame);
    const int k = scene_.measure.min_contacts > 0 ? scene_.measure.min_contacts
                                                  : default_min_contacts(D, scene_.law.friction);
    remove_rattlers<D>(frame.network, frame.bearing, k, analysis);
    contacts_of_.assign(n, 0);
    const auto keys = frame.network.keys();
    for (std::size_t c = 0; c < keys.size(); ++c) {
        if (frame.bearing[c] != 0) {
            ++contacts_of_[keys[c].i];
            if (keys[c].j < n) {
                ++contacts_of_[keys[c].j];
            }
        }
    }
    const int g = axis_;
    std::size_t in_region = 0, non_rattlers = 0, rattlers = 0;
    std::size_t all_contacts = 0, non_rattler_contacts = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (scene_.boundary_grain(i)) {
            continue;
        }
        const double y = state.position[i][g];
        if (!region_.periodic_axis && !(y >= region_.lower[g] && y < region_.upper[g])) {
            continue;
        }
        ++in_region;
        all_contacts += contacts_of_[i];
        if (analysis.non_rattler[i] != 0) {
            ++non_rattlers;
            non_rattler_contacts += analysis.contact_count[i];
        } else {
            ++rattlers;
        }
    }
    z_ = in_region > 0 ? static_cast<double>(all_contacts) / static_cast<double>(in_region) : nan;
    z_star_ = non_rattlers > 0
                  ? static_cast<double>(non_rattler_contacts) / static_cast<double>(non_rattlers)
                  : (in_region > 0 ? 0.0 : nan);
    rattler_fraction_ =
        in_region > 0 ? static_cast<double>(rattlers) / static_cast<double>(in_region) : nan;
}

template <int D>
double Measurements<D>::inertial(double shear_rate, double p) const {
    // I = γ̇ √(m/(P d)) in 3D, γ̇ √(m/P) in 2D (PHYSICS.md §3), P the normal stress σ_gg.
    if (!(p > 0.0)) {
        return nan;
    }
    return std::abs(shear_rate) * std::sqrt(mean_mass_ / (D == 3 ? p * mean_diameter_ : p));
}

template <int D>
void Measurements<D>::measure(const State<D>& state, const FrameContacts<D>& contacts,
                              std::span<double> out) {
    const bool measured = measure_state(state, contacts, out, /*series=*/true);
    if (layers_ == 0 || !measured) {
        sum_.samples = 0;
        return;
    }
    // The interval's mean: the samples taken inside it and this instant, each counted once
    // (docs/theory/measurements.md); contacts that are already interval means (cd, ed) give
    // the contact stress as they are.
    ProfileSum& sum = sum_;
    if (sum.samples > 0) {
        const auto count = static_cast<double>(sum.samples + 1);
        profiles_.lower = (sum.lower + profiles_.lower) / count;
        profiles_.upper = (sum.upper + profiles_.upper) / count;
        for (std::size_t k = 0; k < layers_; ++k) {
            profiles_.solid_fraction[k] =
                (sum.solid_fraction[k] + profiles_.solid_fraction[k]) / count;
            layer_kinetic_[k] = (sum.kinetic[k] + layer_kinetic_[k]) / count;
            if (!contacts.interval_mean) {
                layer_contact_[k] = (sum.contact[k] + layer_contact_[k]) / count;
            }
            // An empty layer has no velocity at that sample: the mean is over the others.
            double occupied = static_cast<double>(sum.occupied[k]);
            Vec<D> velocity = sum.velocity[k];
            double fluctuation = sum.velocity_fluctuation[k];
            if (std::isfinite(profiles_.velocity_fluctuation[k])) {
                occupied += 1.0;
                velocity += profiles_.velocity[k];
                fluctuation += profiles_.velocity_fluctuation[k];
            }
            if (occupied > 0.0) {
                profiles_.velocity[k] = velocity / occupied;
                profiles_.velocity_fluctuation[k] = fluctuation / occupied;
            }
        }
    }
    for (std::size_t k = 0; k < layers_; ++k) {
        profiles_.stress[k] = layer_kinetic_[k] + layer_contact_[k];
    }
    profile_inertial_numbers(state);
    sum.samples = 0;
}

template <int D>
void Measurements<D>::sample(const State<D>& state, const FrameContacts<D>& contacts) {
    if (layers_ == 0) {
        return;
    }
    const bool measured = measure_state(state, contacts, {}, /*series=*/false);
    const std::size_t N = layers_;
    ProfileSum& sum = sum_;
    if (sum.samples == 0) {
        sum.lower = sum.upper = 0.0;
        sum.solid_fraction.assign(N, 0.0);
        sum.velocity.assign(N, Vec<D>::Zero());
        sum.velocity_fluctuation.assign(N, 0.0);
        sum.occupied.assign(N, 0);
        sum.kinetic.assign(N, Tensor<D>::Zero());
        sum.contact.assign(N, Tensor<D>::Zero());
    }
    if (!measured) {
        return; // no grain, or a region with no extent: nothing to add
    }
    ++sum.samples;
    sum.lower += profiles_.lower;
    sum.upper += profiles_.upper;
    for (std::size_t k = 0; k < N; ++k) {
        sum.solid_fraction[k] += profiles_.solid_fraction[k];
        sum.kinetic[k] += layer_kinetic_[k];
        sum.contact[k] += layer_contact_[k];
        if (std::isfinite(profiles_.velocity_fluctuation[k])) {
            sum.velocity[k] += profiles_.velocity[k];
            sum.velocity_fluctuation[k] += profiles_.velocity_fluctuation[k];
            ++sum.occupied[k];
        }
    }
}

template <int D>
bool Measurements<D>::measure_state(const State<D>& state, const FrameContacts<D>& contacts,
                                    std::span<double> out, bool series) {
    std::fill(out.begin(), out.end(), nan);
    const std::size_t n = scene_.grain_count();
    const int g = axis_, f = flow_axis_;
    region_ = find_region(state);
    // The profiles' grid spans the gap before the exclusion; the region is moved in from it.
    profiles_.lower = region_.lower[g];
    profiles_.upper = region_.upper[g];
    if (!region_.periodic_axis) {
        const double cut = scene_.measure.excluded_layers * mean_diameter_;
        region_.lower[g] += cut;
        region_.upper[g] -= cut;
    }
    if (n == 0 || free_grains_ == 0 || region_.empty() ||
        !(region_.upper - region_.lower).allFinite()) {
        // No region (no free grain, or excluded layers wider than the gap): the profiles keep
        // their layers, with no value.
        if (layers_ > 0) {
            profiles_.solid_fraction.assign(layers_, nan);
            profiles_.velocity.assign(layers_, Vec<D>::Constant(nan));
            profiles_.velocity_fluctuation.assign(layers_, nan);
            profiles_.stress.assign(layers_, Tensor<D>::Constant(nan));
            profiles_.inertial_number.assign(layers_, nan);
            layer_kinetic_.assign(layers_, Tensor<D>::Constant(nan));
            layer_contact_.assign(layers_, Tensor<D>::Constant(nan));
            layer_mass_.assign(layers_, 0.0);
        }
        return false;
    }
    const double V = region_.volume();
    const double lo = region_.lower[g], hi = region_.upper[g];
    const double gap = profiles_.upper - profiles_.lower;
    const std::size_t flow_layers =
        layers_ > 0 ? layers_
                    : static_cast<std::size_t>(std::max(1.0, std::floor(gap / mean_diameter_)));
    mean_flow(state, profiles_.lower, profiles_.upper, flow_layers);
    auto in_region = [&](double y) { return region_.periodic_axis || (y >= lo && y < hi); };

    // Profiles' accumulators.
    const std::size_t N = layers_;
    const double h = N > 0 ? gap / static_cast<double>(N) : 0.0;
    if (N > 0) {
        profiles_.solid_fraction.assign(N, 0.0);
        profiles_.velocity.assign(N, Vec<D>::Zero());
        profiles_.velocity_fluctuation.assign(N, 0.0);
        profiles_.stress.assign(N, Tensor<D>::Zero());
        profiles_.inertial_number.assign(N, nan);
        layer_kinetic_.assign(N, Tensor<D>::Zero());
        layer_contact_.assign(N, Tensor<D>::Zero());
        layer_mass_.assign(N, 0.0);
    }
    const bool periodic_grid = region_.periodic_axis;

    // Grains: solid volume, kinetic stress, the velocity fit.
    double solid = 0.0, mass = 0.0, fluctuation = 0.0;
    double sm = 0.0, sy = 0.0, sv = 0.0, syy = 0.0, syv = 0.0;
    Tensor<D> kinetic = Tensor<D>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const double r = 0.5 * scene_.grains.diameter[i];
        const double y = state.position[i][g];
        if (series) { // the region's Φ: a series, not a profile
            solid += region_.periodic_axis
                         ? grain_volume<D>(2.0 * r)
                         : grain_volume_below<D>(hi - y, r) - grain_volume_below<D>(lo - y, r);
        }
        if (N > 0) {
            const double first = std::floor((y - r - profiles_.lower) / h);
            const double last = std::floor((y + r - profiles_.lower) / h);
            for (double k = first; std::abs(first) < 1e15 && k <= last; k += 1.0) {
                long long q = static_cast<long long>(k);
                if (periodic_grid) {
                    q = ((q % static_cast<long long>(N)) + static_cast<long long>(N)) %
                        static_cast<long long>(N);
                } else if (q < 0 || q >= static_cast<long long>(N)) {
                    continue;
                }
                const double below = profiles_.lower + k * h - y;
                profiles_.solid_fraction[static_cast<std::size_t>(q)] +=
                    grain_volume_below<D>(below + h, r) - grain_volume_below<D>(below, r);
            }
        }
        if (scene_.boundary_grain(i)) {
            continue;
        }
        const double m = scene_.grains.mass[i];
        const Vec<D>& v = state.velocity[i];
        const Vec<D> dv = v - flow_of(state, i);
        if (N > 0) {
            const std::size_t k = layer_of(y, profiles_.lower, h, N);
            profiles_.velocity[k] += m * v;
            layer_mass_[k] += m;
            layer_kinetic_[k] += m * dv * dv.transpose();
        }
        if (!in_region(y)) {
            continue;
        }
        kinetic += m * dv * dv.transpose();
        mass += m;
        fluctuation += m * dv.squaredNorm();
        sm += m;
        sy += m * y;
        sv += m * v[f];
        syy += m * y * y;
        syv += m * y * v[f];
    }

    // Contacts: σ_c with each branch weighted by its part inside the region; the layers share
    // each branch by the same rule; mobilisation and fabric over the force-bearing ones.
    // A partial list (ed past frame_collisions in an interval) gives no force-based quantity.
    const bool forces = contacts.complete;
    if (forces && series) {
        coordination(contacts, state);
    } else {
        z_ = z_star_ = rattler_fraction_ = nan;
    }
    Tensor<D> contact = forces ? Tensor<D>::Zero() : Tensor<D>::Constant(nan);
    Tensor<D> fabric = Tensor<D>::Zero();
    Vec<D> moment4 = Vec<D>::Zero();
    double fabric_weight = 0.0, bearing_weight = 0.0, limit_weight = 0.0;
    const double mu = scene_.law.friction, tolerance = scene_.measure.mobilisation_tolerance;
    const std::vector<Vec<D>>& network_force = contacts.network_force();
    for (std::size_t c = 0; forces && c < contacts.size(); ++c) {
        const std::uint32_t i = contacts.i[c], j = contacts.j[c];
        if (j < n && boundary_[i] != 0 && boundary_[j] != 0) {
            continue; // within the boundary: no part of the sample's stress
        }
        const Vec<D>& normal = contacts.normal[c];
        const Vec<D>& force = contacts.force[c];
        const double gap_c = contacts.gap.empty() ? 0.0 : contacts.gap[c];
        const double ri = 0.5 * scene_.grains.diameter[i];
        const bool wall = j >= n;
        const Vec<D> branch =
            branch_vector<D>(normal, gap_c, ri, wall ? 0.0 : 0.5 * scene_.grains.diameter[j]);
        const double y0 = state.position[i][g], y1 = y0 + branch[g];
        const double w = region_.periodic_axis ? 1.0 : segment_fraction(y0, y1, lo, hi);
        const Tensor<D> fl = force * branch.transpose();
        contact += w * fl;
        if (N > 0) {
            for_segment_layers(y0, y1, profiles_.lower, h, N, periodic_grid,
                               [&](std::size_t k, double part) { layer_contact_[k] += part * fl; });
        }
        if (w <= 0.0 || !series || network_->frame.frame_bearing[c] == 0) {
            continue;
        }
        // The network's force: the last step's when the contacts are interval means (cd).
        const Vec<D>& now = network_force[c];
        const double fn = now.dot(normal);
        const double ft = (now - fn * normal).norm();
        bearing_weight += w;
        if (ft >= (1.0 - tolerance) * mu * std::abs(fn)) {
            limit_weight += w;
        }
        if (!wall) {
            fabric += w * normal * normal.transpose();
            moment4 += w * normal.array().pow(4).matrix();
            fabric_weight += w;
        }
    }

    if (series) {
        const Tensor<D> sc = contact / V, sk = kinetic / V, s = sc + sk;
        std::size_t o = 0;
        for (const Tensor<D>* t : {&s, &sc, &sk}) {
            for (int a = 0; a < D; ++a) {
                for (int b = 0; b < D; ++b) {
                    out[o++] = (*t)(a, b);
                }
            }
        }
        const double pressure = s.trace() / D;
        const double normal_stress = s(g, g);
        const double shear_stress = 0.5 * (s(f, g) + s(g, f));
        Vec<D> sigma = Vec<D>::Constant(nan); // ascending
        if (forces) {
            sigma = symmetric_eigenvalues<D>(s);
        }

        out[o++] = pressure;
        out[o++] = normal_stress;
        out[o++] = shear_stress;
        out[o++] = sigma[D - 1] - sigma[0];
        out[o++] = normal_stress > 0.0 ? std::abs(shear_stress) / normal_stress : nan;
        for (int k = 0; k < D; ++k) {
            out[o++] = sigma[D - 1 - k];
        }
        out[o++] = solid / V;
        out[o++] = V;
        out[o++] = z_star_;
        out[o++] = z_;
        out[o++] = rattler_fraction_;
        out[o++] = forces && mu > 0.0 && bearing_weight > 0.0 ? limit_weight / bearing_weight : nan;
        for (int a = 0; a < D; ++a) {
            for (int b = 0; b < D; ++b) {
                out[o++] = forces && fabric_weight > 0.0 ? fabric(a, b) / fabric_weight : nan;
            }
        }
        for (int a = 0; a < D; ++a) {
            out[o++] = forces && fabric_weight > 0.0 ? moment4[a] / fabric_weight : nan;
        }
        // Shear rate: the slope of the mass-weighted least-squares fit of v_f against x_g.
        const double spread = syy / sm - (sy / sm) * (sy / sm);
        const double rate =
            sm > 0.0 && spread > 0.0 ? (syv / sm - (sy / sm) * (sv / sm)) / spread : nan;
        out[o++] = rate;
        out[o++] = inertial(rate, normal_stress);
        out[o++] = mass > 0.0 ? std::sqrt(fluctuation / mass) : nan;
        const LawParameters& law = scene_.law;
        double kappa = nan;
        if (normal_stress > 0.0) {
            if (law.normal == NormalLaw::hertz && law.youngs_modulus > 0.0) {
                kappa = std::pow(law.youngs_modulus / normal_stress, 2.0 / 3.0);
            } else if (law.has_kn()) {
                kappa = law.kn / (D == 3 ? normal_stress * mean_diameter_ : normal_stress);
            }
        }
        out[o++] = kappa;
        double eta = 0.0;
        if (law.cohesion > 0.0) {
            eta = law.has_kn() && normal_stress > 0.0
                      ? law.cohesion * law.cohesion / (law.kn * normal_stress)
                      : nan;
        } else if (law.cohesion_force > 0.0) {
            eta = normal_stress > 0.0
                      ? law.cohesion_force / (normal_stress * std::pow(mean_diameter_, D - 1))
                      : nan;
        }
        out[o++] = eta;
    }

    if (N == 0) {
        return true;
    }
    // Layers: volumes, mean velocities, fluctuations about them, stresses and I.
    const double across = V / (hi - lo);
    const double layer_volume = across * h;
    std::vector<double>& dvk = profiles_.velocity_fluctuation;
    for (std::size_t k = 0; k < N; ++k) {
        profiles_.solid_fraction[k] /= layer_volume;
        layer_kinetic_[k] /= layer_volume;
        layer_contact_[k] /= layer_volume;
        if (!forces) {
            layer_contact_[k].setConstant(nan);
        }
        profiles_.stress[k] = layer_kinetic_[k] + layer_contact_[k];
        if (layer_mass_[k] > 0.0) {
            profiles_.velocity[k] /= layer_mass_[k];
        } else {
            profiles_.velocity[k].setConstant(nan);
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (scene_.boundary_grain(i)) {
            continue;
        }
        const std::size_t k = layer_of(state.position[i][g], profiles_.lower, h, N);
        dvk[k] += scene_.grains.mass[i] * (state.velocity[i] - profiles_.velocity[k]).squaredNorm();
    }
    for (std::size_t k = 0; k < N; ++k) {
        dvk[k] = layer_mass_[k] > 0.0 ? std::sqrt(dvk[k] / layer_mass_[k]) : nan;
    }
    return true;
}

template <int D>
void Measurements<D>::profile_inertial_numbers(const State<D>& state) {
    // Local shear rate by central differences of the layers' mean flow velocity (one-sided at
    // the ends of a bounded gap; across a periodic face the Lees–Edwards jump γ̇ L is added).
    const std::size_t N = profiles_.size();
    const int g = axis_, f = flow_axis_;
    const bool periodic_grid = region_.periodic_axis;
    const double h = N > 0 ? (profiles_.upper - profiles_.lower) / static_cast<double>(N) : 0.0;
    const double jump = state.cell.shear_rate * (state.cell.upper[1] - state.cell.lower[1]);
    auto flow_velocity = [&](long long k) {
        const auto NN = static_cast<long long>(N);
        double add = 0.0;
        if (periodic_grid) {
            while (k < 0) {
                k += NN;
                add -= g == 1 && f == 0 ? jump : 0.0;
            }
            while (k >= NN) {
                k -= NN;
                add += g == 1 && f == 0 ? jump : 0.0;
            }
        }
        return profiles_.velocity[static_cast<std::size_t>(k)][f] + add;
    };
    for (std::size_t k = 0; k < N; ++k) {
        const auto kk = static_cast<long long>(k);
        long long below = kk - 1, above = kk + 1;
        if (!periodic_grid) {
            below = std::max<long long>(below, 0);
            above = std::min<long long>(above, static_cast<long long>(N) - 1);
        }
        if (above == below) {
            continue;
        }
        const double local_rate = (flow_velocity(above) - flow_velocity(below)) /
                                  (static_cast<double>(above - below) * h);
        profiles_.inertial_number[k] = inertial(local_rate, profiles_.stress[k](g, g));
    }
}

template class Measurements<2>;
template class Measurements<3>;

} // namespace grains
