#pragma once
// Free flight: every grain follows its exact ballistic trajectory under gravity, with no
// contacts at all (grains pass through each other and through walls).
//
//     x(t + Δt) = x(t) + v(t) Δt + g Δt²/2,     v(t + Δt) = v(t) + g Δt,
//     θ(t + Δt) = θ(t) + ω Δt (2D),  q(t + Δt) = exp(ω Δt/2) ⊗ q(t) (3D, isotropic inertia),
//
// wrapped on periodic axes. Walls and bodies follow their drive (core/boundary_motion.hpp)
// under no load: imposed motion exactly; a servo axis at v = F_ext/g_p; a massive axis on the
// parabola x + v Δt + (F_ext/M) Δt²/2. The grains of a body translate with it.
//
// It is not a granular method: it is the reference for the parts every method shares (scene,
// state, output, periodic wrapping, the driver), exact to round-off, and the first method the
// command line ran. Selected with `--method free`.
#include "core/boundary_motion.hpp"
#include "core/method.hpp"

namespace grains {

template <int D>
class FreeFlight final : public Method<D> {
  public:
    explicit FreeFlight(const Scene<D>& scene);

    std::string name() const override { return "free"; }
    std::vector<std::string> ignored_inputs() const override;
    void start(State<D>& state) override { boundary_.start(state); }
    // Free flight is exact from any state and keeps no history: a stage (core/run_loop.hpp)
    // goes on from the state, with the boundary re-anchored to the stage's drive.
    void restore(State<D>& state, const MethodHistory& history) override;
    void advance(State<D>& state, double until) override;
    std::uint64_t steps() const override { return steps_; }

  private:
    void move_boundary(State<D>& state, double until) const;

    const Scene<D>& scene_;
    BoundaryMotion<D> boundary_;
    std::uint64_t steps_ = 0;
};

extern template class FreeFlight<2>;
extern template class FreeFlight<3>;

} // namespace grains
