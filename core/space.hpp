#pragma once
// Vectors and rotations in the two dimensions the framework supports.
//
//   D = 2: disks. A spin is a scalar ω (rotation about the out-of-plane axis), an orientation is
//          an angle θ; the cross product of two plane vectors is the scalar a_x b_y − a_y b_x and
//          ω × r = ω (−r_y, r_x).
//   D = 3: spheres. A spin is a vector ω, an orientation is a unit quaternion q (stored w, x, y, z
//          in files; Eigen keeps x, y, z, w in memory).
//
// Physics kernels are written once as templates on D with these helpers.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace grains {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

template <int D>
struct Rotation;

template <>
struct Rotation<2> {
    using Spin = double;        // ω about the out-of-plane axis
    using Orientation = double; // angle θ
    static constexpr int spin_components = 1;
    static constexpr int orientation_components = 1;
};

template <>
struct Rotation<3> {
    using Spin = Eigen::Vector3d;
    using Orientation = Eigen::Quaterniond;
    static constexpr int spin_components = 3;
    static constexpr int orientation_components = 4;
};

template <int D>
using Spin = typename Rotation<D>::Spin;
template <int D>
using Orientation = typename Rotation<D>::Orientation;

template <int D>
inline Spin<D> zero_spin() {
    if constexpr (D == 2) {
        return 0.0;
    } else {
        return Eigen::Vector3d::Zero();
    }
}

template <int D>
inline Orientation<D> identity_orientation() {
    if constexpr (D == 2) {
        return 0.0;
    } else {
        return Eigen::Quaterniond::Identity();
    }
}

inline double cross(const Vec<2>& a, const Vec<2>& b) {
    return a.x() * b.y() - a.y() * b.x();
}
inline Vec<2> cross(double w, const Vec<2>& r) {
    return Vec<2>(-w * r.y(), w * r.x());
}
inline Vec<3> cross(const Vec<3>& a, const Vec<3>& b) {
    return a.cross(b);
}

// |ω|² for the rotational kinetic energy I ω²/2.
inline double squared_norm(double w) {
    return w * w;
}
inline double squared_norm(const Eigen::Vector3d& w) {
    return w.squaredNorm();
}

// Orientation after a rotation at constant spin ω during dt: θ + ω dt in 2D, and in 3D
// q ← exp(ω dt / 2) ⊗ q (ω in the fixed frame), renormalised.
inline double rotated(double theta, double w, double dt) {
    return theta + w * dt;
}
inline Eigen::Quaterniond rotated(const Eigen::Quaterniond& q, const Eigen::Vector3d& w,
                                  double dt) {
    // exp(ω Δt/2) = (cos(θ/2), sin(θ/2) ω/|ω|), θ = |ω| Δt. Below θ = 10⁻², the series to the
    // fourth order is exact to round-off (the next term is (θ/2)⁶/720 < 10⁻¹⁷) and needs no
    // sin, cos or division (Horner form, constant reciprocals): the usual case of a step, and
    // md's every step for every grain.
    const double w2 = w.squaredNorm();
    const double theta2 = w2 * dt * dt;
    double c, s; // cos(θ/2), sin(θ/2)/|ω|
    if (theta2 < 1e-4) {
        constexpr double sixth = 1.0 / 6.0, twenty_fourth = 1.0 / 24.0;
        constexpr double hundred_twentieth = 1.0 / 120.0;
        const double h2 = 0.25 * theta2;
        c = 1.0 - h2 * (0.5 - h2 * twenty_fourth);
        s = 0.5 * dt * (1.0 - h2 * (sixth - h2 * hundred_twentieth));
    } else {
        const double norm = std::sqrt(w2);
        c = std::cos(0.5 * norm * dt);
        s = std::sin(0.5 * norm * dt) / norm;
    }
    const Eigen::Quaterniond dq(c, s * w.x(), s * w.y(), s * w.z());
    Eigen::Quaterniond r = dq * q;
    // The product of unit quaternions is unit up to round-off; one Newton step on 1/‖r‖,
    // r ← r (3 − ‖r‖²)/2, removes that drift to O(ε²) without a square root or a division.
    r.coeffs() *= 0.5 * (3.0 - r.squaredNorm());
    return r;
}

// Grain mass and moment of inertia from diameter d and density ρ. In 2D the density is per unit
// area: disk m = ρ π d²/4, I = m d²/8. In 3D: sphere m = ρ π d³/6, I = m d²/10.
template <int D>
inline double grain_mass(double diameter, double density) {
    if constexpr (D == 2) {
        return density * std::numbers::pi * diameter * diameter / 4.0;
    } else {
        return density * std::numbers::pi * diameter * diameter * diameter / 6.0;
    }
}

template <int D>
inline double grain_inertia(double mass, double diameter) {
    if constexpr (D == 2) {
        return mass * diameter * diameter / 8.0;
    } else {
        return mass * diameter * diameter / 10.0;
    }
}

// Grain volume (area in 2D), for solid fractions.
template <int D>
inline double grain_volume(double diameter) {
    return grain_mass<D>(diameter, 1.0);
}

// The part of a disk (area) or a sphere (volume) of radius r on the side y − y_c ≤ t of a plane
// through its centre's height y_c shifted by t: the circular segment r² acos(−t/r) + t √(r² − t²),
// the spherical cap π (r + t)² (2r − t)/3. For solid fractions in slabs and layers.
template <int D>
inline double grain_volume_below(double t, double r) {
    if (t <= -r) {
        return 0.0;
    }
    if (t >= r) {
        return grain_volume<D>(2.0 * r);
    }
    if constexpr (D == 2) {
        return r * r * std::acos(-t / r) + t * std::sqrt(r * r - t * t);
    } else {
        return std::numbers::pi * (r + t) * (r + t) * (2.0 * r - t) / 3.0;
    }
}

} // namespace grains
