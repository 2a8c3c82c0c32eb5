// EdEngine: the event loop, the prediction of a grain's next event and the four event handlers
// (solvers/ed/ed_engine.hpp describes the algorithm).
#include "core/errors.hpp"
#include "solvers/ed/ed_engine.hpp"
#include "solvers/ed/ed_flight.hpp"

#include <algorithm>
#include <cmath>

namespace grains::ed {

namespace {

// How often (in events) the engine reports its progress: 2¹⁴ events are a few to a few tens of
// milliseconds, so the progress line appears after its first second (2²⁰ events took seconds
// on large packings); a report costs a clock read.
constexpr std::uint64_t progress_interval = std::uint64_t{1} << 14;
// How often (in events) the engine looks at the stop flag: a few microseconds of events, and
// no atomic load in the loop's common path.
constexpr std::uint64_t stop_interval = 1024;

} // namespace

template <int D>
template <class F>
void EdEngine<D>::dispatch(F&& f) {
    const bool lists = model_.lists;
    const bool gravity = gravity_.squaredNorm() > 0.0;
    const bool fixed = any_fixed_;
    auto with = [&]<bool L, bool G>() {
        fixed ? f.template operator()<L, G, true>() : f.template operator()<L, G, false>();
    };
    if (lists) {
        gravity ? with.template operator()<true, true>() : with.template operator()<true, false>();
    } else {
        gravity ? with.template operator()<false, true>()
                : with.template operator()<false, false>();
    }
}

template <int D>
void EdEngine<D>::predict_all() {
    dispatch([&]<bool L, bool G, bool F>() {
        for (std::uint32_t i = 0; i < n_; ++i) {
            predict<L, G, F>(i);
        }
    });
}

template <int D>
void EdEngine<D>::run_until(double until) {
    dispatch([&]<bool L, bool G, bool F>() { loop<L, G, F>(until); });
}

template <int D>
template <bool Lists, bool Gravity, bool Fixed>
void EdEngine<D>::loop(double until) {
    stopped_ = false;
    if (n_ == 0) {
        return;
    }
    std::uint64_t interval_events = 0;
    for (;;) {
        const Calendar::Entry top = calendar_.top();
        if (!(top.time <= until)) {
            break;
        }
        const std::uint32_t i = top.grain;
        if (++interval_events > model_.max_events_per_interval) {
            fail_watchdog(i, until);
        }
        now_ = top.time;
        ++counts_.events;
        const Event event = event_[i];
        if constexpr (Lists) {
            // Asked for early, while the grains are advanced and collide: the lists the
            // predictions will read.
            __builtin_prefetch(lists_.begin(i));
            if (event.kind == EventKind::grain) {
                __builtin_prefetch(lists_.begin(event.partner));
            }
        }
        if (event.kind == EventKind::grain) {
            __builtin_prefetch(&flight_[event.partner]);
        }
        advance<Gravity, Fixed>(i, now_);
        switch (event.kind) {
        case EventKind::grain: {
            const std::uint32_t j = event.partner;
            if (counter_[j] != event.partner_counter) {
                ++counts_.stale;
                break;
            }
            advance<Gravity, Fixed>(j, now_);
            const std::int32_t moved = collide<Fixed>(i, j);
            if (!Fixed || !fixed_[j]) {
                predict<Lists, Gravity, Fixed>(j);
            }
            if (moved >= 0) {
                body_moved<Lists, Gravity, Fixed>(static_cast<std::size_t>(moved));
            }
            break;
        }
        case EventKind::wall:
            if (collide_wall(i, event.partner)) {
                wall_moved<Lists, Gravity, Fixed>(event.partner, i);
            }
            break;
        case EventKind::breakpoint:
            change_segment(i);
            break;
        case EventKind::crossing:
            cross_face(i, event.face);
            break;
        case EventKind::rebuild:
            rebuild_list<Fixed>(i);
            break;
        case EventKind::shear:
            ++counts_.shear_checks;
            break;
        case EventKind::none:
            break;
        }
        predict<Lists, Gravity, Fixed>(i);
        if ((counts_.events & (progress_interval - 1)) == 0 && progress_) {
            progress_(now_);
        }
        if ((counts_.events & (stop_interval - 1)) == 0 && stop_ != nullptr &&
            stop_->load(std::memory_order_relaxed) != 0) {
            stopped_ = true;
            break;
        }
        if (counts_.events == next_renumber_) {
            renumber();
            next_renumber_ += model_.renumber_interval;
        }
    }
}

template <int D>
template <bool Gravity, bool Fixed>
void EdEngine<D>::advance(std::uint32_t i, double t) {
    Flight<D>& f = flight_[i];
    const double dt = t - f.t;
    if constexpr (Gravity) {
        if (!Fixed || !fixed_[i]) {
            f.x += dt * f.v + (0.5 * dt * dt) * gravity_;
            f.v += dt * gravity_;
            f.t = t;
            return;
        }
    }
    if constexpr (Fixed) {
        if (fixed_[i]) {
            // Imposed motion: a body's grain accelerates on a piecewise-linear segment (for a
            // fixed grain a = 0 and the bits are those of x + v dt).
            const Vec<D>& a = boundary_acceleration_[i];
            f.x += dt * f.v + (0.5 * dt * dt) * a;
            f.v += dt * a;
            f.t = t;
            return;
        }
    }
    f.x += dt * f.v;
    f.t = t;
}

template <int D>
template <bool Lists, bool Gravity, bool Fixed>
void EdEngine<D>::predict(std::uint32_t i) {
    const Flight<D>& fi = flight_[i]; // at now_
    const bool fixed_i = Fixed && fixed_[i];
    Vec<D> ai = Gravity && !fixed_i ? gravity_ : Vec<D>::Zero();
    if constexpr (Fixed) {
        if (fixed_i) {
            ai = boundary_acceleration_[i];
        }
    }
    Event event;
    double tmin;
    if constexpr (Lists) {
        tmin = shell_exit<D>(fi.x - centre_[i], fi.v, ai, half_skin_);
        event.kind = EventKind::rebuild;
    } else {
        tmin = crossing_time(i, ai, event.face);
        event.kind = EventKind::crossing;
    }
    if constexpr (Fixed) {
        // A body's grain flies its present segment only up to the next point of the schedule:
        // that point bounds every search below (a contact found beyond it would be on a flight
        // the grain no longer has).
        if (fixed_i && body_of_[i] >= 0) {
            const double change =
                scene_.bodies[static_cast<std::size_t>(body_of_[i])].velocity.next_change(now_);
            if (change - now_ < tmin) {
                tmin = change - now_;
                event = {0, 0, EventKind::breakpoint, 0};
            }
        }
    }

    // j's image at `offset` from j; with Jump, moving at `jump` along the flow axis relative to
    // j (Lees–Edwards: s_1 γ̇ L_1), so that the relative motion stays linear.
    auto test = [&]<bool Jump>(std::uint32_t j, const Vec<D>& offset, double jump) {
        if (j == i) {
            return;
        }
        bool fixed_j = false;
        if constexpr (Fixed) {
            fixed_j = fixed_[j] != 0;
            if (fixed_i && fixed_j) {
                return;
            }
        }
        const Flight<D>& fj = flight_[j];
        const double dtj = now_ - fj.t;
        Vec<D> xj = fj.x + dtj * fj.v;
        Vec<D> vj = fj.v;
        Vec<D> aj = Gravity ? gravity_ : Vec<D>::Zero();
        if constexpr (Fixed) {
            if (fixed_j) {
                aj = boundary_acceleration_[j];
                xj += (0.5 * dtj * dtj) * aj;
                vj += dtj * aj;
            }
        }
        if constexpr (Gravity) {
            if (!fixed_j) {
                xj += (0.5 * dtj * dtj) * gravity_;
                vj += dtj * gravity_;
            }
        }
        const Vec<D> l0 = xj + offset - fi.x;
        Vec<D> u = vj - fi.v;
        if constexpr (Jump) {
            u[0] += jump;
        }
        const double sigma = fi.radius + fj.radius;
        double tau;
        const Vec<D> da = aj - ai;
        if (Fixed && fixed_i != fixed_j && da.squaredNorm() > 0.0) {
            // A free grain and one of imposed motion whose accelerations differ (gravity, or a
            // body's segment): parabolic relative motion, a quartic clearance.
            const double horizon = std::min(tmin, escape_bound<D>(l0, u, da, sigma));
            tau = first_entry(contact_clearance<D>(l0, u, da, sigma), horizon);
        } else {
            tau = first_contact_linear<D>(l0, u, sigma, tmin);
        }
        // Two partners at the same time: the lower scene index, whatever the engine's order.
        if (tau < tmin || (tau == tmin && event.kind == EventKind::grain &&
                           scene_index_[j] < scene_index_[event.partner])) {
            tmin = tau;
            event = {j, counter_[j], EventKind::grain, 0};
        }
    };
    if constexpr (Lists) {
        const std::uint32_t* end = lists_.end(i);
        // The neighbours' records are scattered cache lines: asked for all at once, their
        // misses overlap instead of following one another (each test's branches stall the
        // pipeline on its own load).
        for (const std::uint32_t* e = lists_.begin(i); e != end; ++e) {
            __builtin_prefetch(&flight_[NeighbourLists::grain_of(*e)]);
        }
        for (const std::uint32_t* e = lists_.begin(i); e != end; ++e) {
            test.template operator()<false>(NeighbourLists::grain_of(*e),
                                            offset_[NeighbourLists::shift_of(*e)], 0.0);
        }
    } else if (sheared_ && grid_.on_gradient_edge(grid_.cell(i))) {
        // Lees–Edwards: the rows across the gradient axis slide at γ̇ L_1; their stencil at
        // Δ(now) holds every image that comes near while Δ moves by less than one cell, so the
        // search stops there (a shear event: the grain predicts again with the rows moved).
        if (shear_horizon_ < tmin) {
            tmin = shear_horizon_;
            event = {0, 0, EventKind::shear, 0};
        }
        std::int64_t wraps = 0;
        const double delta = shear_offset(now_, wraps);
        std::array<typename CellGrid<D>::ShearedNeighbour, CellGrid<D>::max_sheared_stencil>
            stencil;
        const int cells = grid_.sheared_stencil(grid_.cell(i), delta, shear_margin_, stencil);
        for (int c = 0; c < cells; ++c) {
            const auto& s = stencil[c].shift;
            Vec<D> offset;
            for (int a = 0; a < D; ++a) {
                offset[a] = s[a] * period_[a];
            }
            offset[0] += s[1] * delta;
            const double jump = s[1] * shear_speed_;
            for (std::uint32_t j = grid_.first(stencil[c].cell); j != CellGrid<D>::empty;
                 j = grid_.next(j)) {
                test.template operator()<true>(j, offset, jump);
            }
        }
    } else {
        std::array<typename CellGrid<D>::Neighbour, 27> stencil;
        const int cells = grid_.stencil(grid_.cell(i), stencil);
        for (int c = 0; c < cells; ++c) {
            for (std::uint32_t j = grid_.first(stencil[c].cell); j != CellGrid<D>::empty;
                 j = grid_.next(j)) {
                test.template operator()<false>(j, offset_[stencil[c].shift], 0.0);
            }
        }
    }
    if (!fixed_i) {
        for (std::uint32_t w = 0; w < scene_.walls.size(); ++w) {
            // Clearance h(τ) = (x(τ) − p(τ))·n − r: quadratic, the wall's normal acceleration
            // A (massive wall) subtracted from the grain's.
            const Vec<D>& normal = scene_.walls[w].normal;
            const double h0 = (fi.x - wall_point(w, now_)).dot(normal) - fi.radius;
            const double rate = (fi.v - wall_velocity(w, now_)).dot(normal);
            const double tau =
                first_entry_quadratic(h0, rate, ai.dot(normal) - wall_[w].acceleration);
            if (tau < tmin) {
                tmin = tau;
                event = {w, 0, EventKind::wall, 0};
            }
        }
    }
    event_[i] = event;
    calendar_.set(i, now_ + tmin);
}

template <int D>
double EdEngine<D>::crossing_time(std::uint32_t i, const Vec<D>& a, std::uint8_t& face) const {
    const Flight<D>& f = flight_[i];
    const std::uint32_t cell = grid_.cell(i);
    double best = never;
    face = 0;
    for (int axis = 0; axis < D; ++axis) {
        const double hi = grid_.upper_face(cell, axis);
        const double lo = grid_.lower_face(cell, axis);
        // Upwards the clearance is hi − x, downwards x − lo: each crossed while it decreases.
        if (hi < never) {
            const double tau = first_entry_quadratic(hi - f.x[axis], -f.v[axis], -a[axis]);
            if (tau < best) {
                best = tau;
                face = static_cast<std::uint8_t>(2 * axis + 1);
            }
        }
        if (lo > -never) {
            const double tau = first_entry_quadratic(f.x[axis] - lo, f.v[axis], a[axis]);
            if (tau < best) {
                best = tau;
                face = static_cast<std::uint8_t>(2 * axis);
            }
        }
    }
    return best;
}

template <int D>
void EdEngine<D>::integrate_kinetic(double t) {
    const double tau = t - kinetic_time_;
    if (tau == 0.0) {
        return;
    }
    const double gp = gravity_.dot(momentum_);
    const double mg2 = free_mass_ * gravity_.squaredNorm();
    kinetic_integral_ += kinetic_ * tau + 0.5 * gp * tau * tau + mg2 * tau * tau * tau / 6.0;
    kinetic_ += gp * tau + 0.5 * mg2 * tau * tau;
    momentum_ += (free_mass_ * tau) * gravity_;
    kinetic_time_ = t;
    if (cell_sums_) {
        integrate_shear(t);
    }
}

template <int D>
void EdEngine<D>::count_collision(std::uint32_t i) {
    // The collapse test: every collapse_block collisions of a grain must take at least
    // collapse_block / R. Done before the collision changes anything, so that a failure leaves
    // the state as it was.
    const std::uint32_t c = counter_[i] + 1;
    if (c % collapse_block == 0) {
        if (now_ - block_start_[i] < collapse_block / model_.max_collision_rate) {
            fail_collapse(i);
        }
        block_start_[i] = now_;
    }
    counter_[i] = c;
    ++counts_.grain_collisions;
}

template <int D>
void EdEngine<D>::rotate_to(std::uint32_t i, double t) {
    orientation_[i] = rotated(orientation_[i], spin_[i], t - orientation_time_[i]);
    orientation_time_[i] = t;
}

template <int D>
void EdEngine<D>::record(std::uint32_t i, std::uint32_t j, const std::array<std::int32_t, D>& shift,
                         const Vec<D>& normal, const Impact<D>& impact) {
    ++interval_collisions_;
    const std::size_t cap = records_.size();
    if (cap == 0) {
        return;
    }
    const std::uint32_t body = j < n_ ? scene_index_[j] : j; // the scene's indices
    records_[record_next_] = {scene_index_[i], body, shift, impact.sliding, normal, impact.impulse};
    record_next_ = record_next_ + 1 == cap ? 0 : record_next_ + 1;
    record_count_ = std::min(record_count_ + 1, cap);
}

template <int D>
template <bool Fixed>
std::int32_t EdEngine<D>::collide(std::uint32_t i, std::uint32_t j) {
    if (Fixed && fixed_[i]) {
        std::swap(i, j); // the free grain first: j is then the body of imposed motion, if any
    }
    Flight<D>& fi = flight_[i];
    Flight<D>& fj = flight_[j];
    // The image of j that touches i is the nearest one (at contact |ℓ_a| ≤ σ < L_a/2).
    Vec<D> l = fj.x - fi.x;
    std::array<std::int32_t, D> shift{};
    double jump = 0.0; // Lees–Edwards: the velocity of j's image relative to j, along axis 0
    if (sheared_) {
        // The gradient axis first: an image across it is displaced by s_1 Δ along the flow
        // axis (Cell::offset) and moves at s_1 γ̇ L_1 (Cell::velocity_jump).
        const double k = std::nearbyint(l[1] * inverse_period_[1]);
        l[1] -= k * period_[1];
        shift[1] = -static_cast<std::int32_t>(k);
        if (shift[1] != 0) {
            std::int64_t wraps = 0;
            l[0] += shift[1] * shear_offset(now_, wraps);
            jump = shift[1] * shear_speed_;
        }
    }
    for (int a = 0; a < D; ++a) {
        if (period_[a] > 0.0 && (a != 1 || !sheared_)) {
            const double k = std::nearbyint(l[a] * inverse_period_[a]);
            l[a] -= k * period_[a];
            shift[a] = -static_cast<std::int32_t>(k);
        }
    }
    const double distance = l.norm();
    const double sigma = fi.radius + fj.radius;
    if (sigma - distance > model_.overlap_tolerance) {
        fail_overlap(i, j, sigma - distance);
    }
    const bool fixed_j = Fixed && fixed_[j];
    count_collision(i);
    if (!fixed_j) {
        count_collision(j);
    }
    ++counts_.collisions;
    const Vec<D> n = l / distance;
    Vec<D> vj = fj.v; // of the image that touches i
    if (jump != 0.0) {
        vj[0] += jump;
    }
    const double gn = std::min(l.dot(vj - fi.v), 0.0) / distance;
    ImpactBody<D> bi{fi.v, spin_[i], inverse_mass_[i], inverse_inertia_[i], fi.radius};
    ImpactBody<D> bj{vj, spin_[j], inverse_mass_[j], inverse_inertia_[j], fj.radius};
    // A grain of a massive body: the body's inverse mass W = diag(w) (docs/theory/ed.md,
    // "Driven boundaries"), isotropic (w = 1/M on every axis: Walton's law with m_j = M and no
    // rotation) or, with velocity axes, seen along n only (n·W n, smooth collisions).
    std::int32_t moved = -1;
    if (Fixed && fixed_j && body_of_[j] >= 0 &&
        body_[static_cast<std::size_t>(body_of_[j])].massive) {
        moved = body_of_[j];
        const BodyFlight& body = body_[static_cast<std::size_t>(moved)];
        if (body.isotropic) {
            bj.inverse_mass = body.inverse_mass[0];
        } else {
            bj.normal_inverse_mass = n.cwiseProduct(n).dot(body.inverse_mass);
        }
    }
    ImpactLaw law = model_.law;
    const double tc = model_.tc;
    if (tc > 0.0 &&
        (now_ - last_collision_[i] < tc || (!fixed_j && now_ - last_collision_[j] < tc))) {
        // TC model: no dissipation, normal or tangential (e_N = 1, no tangential impulse).
        law = {1.0, -1.0, 0.0};
        ++counts_.tc_elastic;
    }
    const Impact<D> impact = collision_impulse<D>(n, gn, bi, bj, law);
    if (!impact.impulse.allFinite()) {
        fail_impulse(i, j);
    }
    integrate_kinetic(now_);
    if (cell_sums_) {
        add_shear_terms(i, -1.0);
        if (!fixed_j) {
            add_shear_terms(j, -1.0);
        }
    }
    const double before =
        fi.v.squaredNorm() * mass_[i] + (fixed_j ? 0.0 : fj.v.squaredNorm() * mass_[j]);
    apply_impulse<D>(n, impact, bi, bj);
    fi.v = bi.v;
    if (impact.rough) {
        rotate_to(i, now_); // orientations turned with the old spins up to now
        rotate_to(j, now_);
        spin_[i] = bi.w;
        if (!fixed_j) {
            spin_[j] = bj.w;
        }
    }
    last_collision_[i] = now_;
    last_partner_[i] = j;
    last_partner_[j] = i;
    if (!fixed_j) {
        fj.v = bj.v;
        if (jump != 0.0) {
            // Back to j's own velocity; the work of the sliding image on the pair, −P·s_1 γ̇ L_1
            // e_0, goes to the boundary (the kinetic energy changes by −𝒟 − P·J).
            fj.v[0] -= jump;
            boundary_work_ -= impact.impulse[0] * jump;
        }
        last_collision_[j] = now_;
        kinetic_ += 0.5 * (fi.v.squaredNorm() * mass_[i] + fj.v.squaredNorm() * mass_[j] - before);
    } else {
        kinetic_ += 0.5 * (fi.v.squaredNorm() * mass_[i] - before);
        momentum_ -= impact.impulse;
        // Work of the imposed motion: −P·u_j, u_j the velocity of j's contact point; for a
        // massive body −P·(u⁻ + u⁺)/2, its velocity taking W P.
        Vec<D> uj = fj.v - fj.radius * cross(spin_[j], n);
        if (moved >= 0) {
            BodyFlight& body = body_[static_cast<std::size_t>(moved)];
            advance_body(static_cast<std::size_t>(moved));
            const Vec<D> dv = body.inverse_mass.cwiseProduct(impact.impulse);
            body.velocity += dv;
            uj += 0.5 * dv;
        }
        boundary_work_ -= impact.impulse.dot(uj);
        if (body_of_[j] >= 0) {
            // The load on j's body: P at j's contact point x_j − R_j n, whose arm about the
            // body's centre is r_j − R_j n.
            const std::size_t b = static_cast<std::size_t>(body_of_[j]);
            body_impulse_[b] += impact.impulse;
            body_angular_impulse_[b] +=
                cross(arm_[j], impact.impulse) - fj.radius * cross(n, impact.impulse);
        }
    }
    dissipated_ += impact.dissipated;
    virial_ += l.dot(impact.impulse);
    if (cell_sums_) {
        add_shear_terms(i, 1.0);
        if (!fixed_j) {
            add_shear_terms(j, 1.0);
        }
        shear_virial_ += l[1] * impact.impulse[0];
    }
    record(i, j, shift, n, impact);
    return moved;
}

template <int D>
template <bool Lists, bool Gravity, bool Fixed>
void EdEngine<D>::body_moved(std::size_t b) {
    // Body b's velocity changed at now_: each of its grains is brought to now_ on its old flight,
    // takes the body's velocity (one number for all, so they stay rigidly together), changes its
    // counter (partners' events on the old flight are stale) and predicts again against its
    // neighbours: O(grains of the body × neighbours) a collision with the body.
    const Vec<D>& v = body_[b].velocity;
    for (std::uint32_t k = body_first_[b]; k < body_first_[b + 1]; ++k) {
        const std::uint32_t i = slot_[body_grains_[k]];
        advance<Gravity, Fixed>(i, now_);
        flight_[i].v = v;
        ++counter_[i];
        predict<Lists, Gravity, Fixed>(i);
    }
}

template <int D>
bool EdEngine<D>::collide_wall(std::uint32_t i, std::uint32_t w) {
    Flight<D>& fi = flight_[i];
    const Wall<D>& wall = scene_.walls[w];
    WallFlight& flight = wall_[w];
    const bool massive = flight.inverse_mass > 0.0;
    if (massive) {
        // The wall's clock to now: its parabola s + V τ + A τ²/2.
        const double tau = now_ - flight.t;
        flight.offset += flight.normal_velocity * tau + 0.5 * flight.acceleration * tau * tau;
        flight.normal_velocity += flight.acceleration * tau;
        flight.t = now_;
    }
    const Vec<D> p = wall_point(w, now_);
    const Vec<D> u = wall_velocity(w, now_);
    const double gap = (fi.x - p).dot(wall.normal) - fi.radius;
    const std::uint32_t body = static_cast<std::uint32_t>(n_ + w);
    if (-gap > model_.overlap_tolerance) {
        fail_overlap(i, body, -gap);
    }
    count_collision(i);
    ++counts_.wall_collisions;
    const Vec<D> n = -wall.normal; // from the grain to the wall
    const double gn = std::min((fi.v - u).dot(wall.normal), 0.0);
    ImpactBody<D> bi{fi.v, spin_[i], inverse_mass_[i], inverse_inertia_[i], fi.radius};
    ImpactBody<D> bw{u, zero_spin<D>(), 0.0, 0.0, 0.0, flight.inverse_mass};
    ImpactLaw law = model_.law;
    if (model_.tc > 0.0 && now_ - last_collision_[i] < model_.tc) {
        law = {1.0, -1.0, 0.0};
        ++counts_.tc_elastic;
    }
    const Impact<D> impact = collision_impulse<D>(n, gn, bi, bw, law);
    if (!impact.impulse.allFinite()) {
        fail_impulse(i, body);
    }
    integrate_kinetic(now_);
    if (cell_sums_) {
        add_shear_terms(i, -1.0);
    }
    const double before = fi.v.squaredNorm() * mass_[i];
    apply_impulse<D>(n, impact, bi, bw);
    fi.v = bi.v;
    if (cell_sums_) {
        add_shear_terms(i, 1.0);
    }
    if (impact.rough) {
        rotate_to(i, now_);
        spin_[i] = bi.w;
    }
    last_collision_[i] = now_;
    last_partner_[i] = body;
    kinetic_ += 0.5 * (fi.v.squaredNorm() * mass_[i] - before);
    momentum_ -= impact.impulse;
    // The wall's work on the grain, −P·(u⁻ + u⁺)/2 (ed_collision.hpp); u⁺ = u⁻ unless massive,
    // whose normal velocity takes P·n/M.
    const double dv = flight.inverse_mass * impact.impulse.dot(wall.normal);
    boundary_work_ -= impact.impulse.dot(u + (0.5 * dv) * wall.normal);
    flight.normal_velocity += dv;
    wall_impulse_[w] += impact.impulse;
    dissipated_ += impact.dissipated;
    record(i, body, std::array<std::int32_t, D>{}, n, impact);
    return massive;
}

template <int D>
template <bool Lists, bool Gravity, bool Fixed>
void EdEngine<D>::wall_moved(std::uint32_t w, std::uint32_t collided) {
    // Wall w's flight changed at now_: every free grain's meeting with it is recomputed from the
    // grain's flight at now_ (the records are not touched). A grain whose event was that wall is
    // predicted again; another takes the wall as its event if it now comes first. Grains of
    // imposed motion never meet walls. The grain that collided is predicted by the loop.
    const Vec<D>& normal = scene_.walls[w].normal;
    const double pn = (wall_point(w, now_)).dot(normal);
    const double vn = wall_velocity(w, now_).dot(normal);
    const double an =
        Gravity ? gravity_.dot(normal) - wall_[w].acceleration : -wall_[w].acceleration;
    for (std::uint32_t k = 0; k < n_; ++k) {
        if (k == collided || (Fixed && fixed_[k])) {
            continue;
        }
        if (event_[k].kind == EventKind::wall && event_[k].partner == w) {
            advance<Gravity, Fixed>(k, now_);
            predict<Lists, Gravity, Fixed>(k);
            continue;
        }
        const Flight<D>& f = flight_[k];
        const double dt = now_ - f.t;
        double h0 = (f.x + dt * f.v).dot(normal) - pn - f.radius;
        double rate = f.v.dot(normal) - vn;
        if constexpr (Gravity) {
            h0 += 0.5 * dt * dt * gravity_.dot(normal);
            rate += dt * gravity_.dot(normal);
        }
        const double t = now_ + first_entry_quadratic(h0, rate, an);
        if (t < calendar_.time_of(k)) {
            event_[k] = {w, 0, EventKind::wall, 0};
            calendar_.set(k, t);
        }
    }
}

template <int D>
void EdEngine<D>::change_segment(std::uint32_t i) {
    // A point of the body's schedule: the grain (advanced to now_ on its old segment) takes the
    // program's velocity there, exactly, and the next segment's acceleration; its counter
    // changes so that partners' events predicted on the old flight are stale.
    const VelocityProgram<D>& program =
        scene_.bodies[static_cast<std::size_t>(body_of_[i])].velocity;
    flight_[i].v = program.at(now_);
    boundary_acceleration_[i] = program.acceleration(now_);
    ++counter_[i];
}

template <int D>
void EdEngine<D>::cross_face(std::uint32_t i, std::uint8_t face) {
    const int axis = face / 2;
    const int period = grid_.move_across(i, axis, (face & 1) != 0);
    if (period != 0) {
        if (axis == 1 && sheared_) {
            cross_gradient_face(i, period);
        } else {
            flight_[i].x[axis] -= period * period_[axis];
            image_[i][axis] += period;
        }
    }
    ++counts_.crossings;
}

template <int D>
template <bool Fixed>
void EdEngine<D>::rebuild_list(std::uint32_t i) {
    Flight<D>& f = flight_[i];
    scene_.box.wrap(f.x, image_[i]);
    centre_[i] = f.x;
    grid_.remove(i);
    grid_.insert(i, grid_.cell_of_point(f.x));
    // i's entry in each old neighbour's list: i at the opposite shift, listed once. The rows
    // are asked for all at once first, so that their misses overlap.
    for (const std::uint32_t* e = lists_.begin(i); e != lists_.end(i); ++e) {
        __builtin_prefetch(lists_.begin(NeighbourLists::grain_of(*e)));
    }
    for (const std::uint32_t* e = lists_.begin(i); e != lists_.end(i); ++e) {
        const std::uint32_t back = shift_codes<D> - 1 - NeighbourLists::shift_of(*e);
        lists_.remove(NeighbourLists::grain_of(*e), NeighbourLists::entry_of(i, back));
    }
    lists_.clear(i);
    const bool fixed_i = Fixed && fixed_[i];
    const double widest = f.radius + 0.5 * model_.d_max + model_.skin;
    std::array<typename CellGrid<D>::Neighbour, 27> stencil;
    const int cells = grid_.stencil(grid_.cell(i), stencil);
    for (int c = 0; c < cells; ++c) {
        const Vec<D> offset = offset_[stencil[c].shift];
        for (std::uint32_t j = grid_.first(stencil[c].cell); j != CellGrid<D>::empty;
             j = grid_.next(j)) {
            if (j == i || (Fixed && fixed_i && fixed_[j])) {
                continue;
            }
            // First against the largest cutoff, from the centres alone: most candidates of the
            // 3^D cells are beyond it, and their flight records (the radius) are not read.
            const Vec<D> l = centre_[j] + offset - f.x;
            const double l2 = l.squaredNorm();
            if (!(l2 < widest * widest)) {
                continue;
            }
            const double cut = f.radius + flight_[j].radius + model_.skin;
            if (l2 < cut * cut) {
                lists_.add(i, j, stencil[c].shift);
                lists_.add(j, i, shift_codes<D> - 1 - stencil[c].shift);
            }
        }
    }
    ++counts_.rebuilds;
}

// The handlers defined here are used only by this file's loop; the class's explicit
// instantiation (ed_engine.cpp) cannot see them, so they are instantiated here.
template void EdEngine<2>::predict_all();
template void EdEngine<2>::run_until(double);
template double EdEngine<2>::crossing_time(std::uint32_t, const Vec<2>&, std::uint8_t&) const;
template void EdEngine<2>::integrate_kinetic(double);
template void EdEngine<2>::count_collision(std::uint32_t);
template void EdEngine<2>::rotate_to(std::uint32_t, double);
template void EdEngine<2>::record(std::uint32_t, std::uint32_t, const std::array<std::int32_t, 2>&,
                                  const Vec<2>&, const Impact<2>&);
template bool EdEngine<2>::collide_wall(std::uint32_t, std::uint32_t);
template void EdEngine<2>::change_segment(std::uint32_t);
template void EdEngine<2>::cross_face(std::uint32_t, std::uint8_t);
template void EdEngine<3>::predict_all();
template void EdEngine<3>::run_until(double);
template double EdEngine<3>::crossing_time(std::uint32_t, const Vec<3>&, std::uint8_t&) const;
template void EdEngine<3>::integrate_kinetic(double);
template void EdEngine<3>::count_collision(std::uint32_t);
template void EdEngine<3>::rotate_to(std::uint32_t, double);
template void EdEngine<3>::record(std::uint32_t, std::uint32_t, const std::array<std::int32_t, 3>&,
                                  const Vec<3>&, const Impact<3>&);
template bool EdEngine<3>::collide_wall(std::uint32_t, std::uint32_t);
template void EdEngine<3>::change_segment(std::uint32_t);
template void EdEngine<3>::cross_face(std::uint32_t, std::uint8_t);

} // namespace grains::ed
