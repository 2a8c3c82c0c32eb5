#pragma once
// ed's engine: hard grains in exact free flight between instantaneous binary collisions, one
// event at a time (docs/theory/ed.md). solvers/ed/event_driven.hpp wraps it as a Method.
//
// Local clocks (delayed updates, Lubachevsky 1991): grain i's flight record holds its position
// and velocity at its own time t_i; it is brought to the present only when an event involves it,
// so an event costs O(1) grains, never O(n). synchronise() computes every grain at an instant
// for the output without touching the records: output instants do not change the trajectory.
//
// One event per grain (Smallenburg 2022): a grain's scheduled event is the earliest of its
// predicted collisions with its neighbours and walls and of its boundary event (crossing a face
// of its cell, or leaving its neighbour-list shell); the calendar (ed_event_heap.hpp) orders the
// grains by that time. A collision changes the two grains' collision counters; an event of grain
// k with partner i stores i's counter when predicted and is stale, when it comes up, if the
// counter has changed since (k then predicts again). Why this finds every collision: the next
// collision of a pair (i, j) was predicted by whichever of the two changed its trajectory last,
// against the other's current trajectory, so it is never later than that grain's event.
//
// An event:
//   grain–grain  bring j to t, apply the collision operator (ed_collision.hpp, with the TC
//                model), count, predict i and j;
//   grain–wall   likewise with the wall as a body of infinite mass moving at its velocity;
//   crossing     (cell lists) move i to the next cell, wrapping its position across a period;
//   rebuild      (neighbour lists) wrap i into the box, centre its shell on it, remove it from
//                its old neighbours' lists and list it with the grains of its 3^D cells;
// then predict i again. Per event: O(neighbours + walls) work, O(log n) in the calendar, no
// allocation (the lists grow their stride at most a few times in a run), no virtual call (the
// loop is instantiated per neighbour mode, gravity, and presence of fixed grains).
//
// Renumbering (ed_renumber.cpp): the engine numbers the grains in its own order, that of the
// cells along a Morton curve, so that grains near each other in space are near each other in
// memory (a prediction reads the records of 10–30 neighbours: in the scene's order they are
// scattered over the arrays, and at 10⁵ grains and beyond every one is a cache miss). It
// renumbers at the start and every model.renumber_interval events. The numbering is invisible
// outside: every interface (synchronise, records, collisions_of, messages) speaks of the scene's
// indices, and ties (two events at the same time, two partners at the same time) are broken by
// the scene's index, so that the events and every floating-point result are bitwise the same
// with or without renumbering.
//
// Fixed grains move with their imposed velocity and spin, without gravity, and take part in
// collisions as bodies of infinite mass; their counters never change (their trajectory never
// does). Two fixed grains, or a fixed grain and a wall, never collide.
//
// Driven boundaries (docs/theory/ed.md, "Driven boundaries"):
//   bodies       the grains of a rigid body with imposed velocity are grains of imposed motion
//                like fixed ones (infinite mass, no spin), flying x + v τ + a_b τ²/2 with the
//                body's acceleration a_b on the current segment of its piecewise-linear
//                velocity. Each grain of the body has the next point of the schedule among its
//                event candidates (EventKind::breakpoint): there it takes the program's
//                velocity and the next segment's acceleration, and its counter changes, so that
//                the partners' events predicted on the old flight become stale. A massive
//                body (force axes with a mass M; its velocity axes constant) accelerates at
//                F_ext/M on its force axes; a collision with one of its grains gives it W P,
//                W = diag(1/M on force axes, 0 on velocity axes): Walton's law with m_j = M when
//                every axis is a force axis, a smooth collision through n·W n otherwise (rough
//                ones refused: SceneError). Then every grain of the body takes the new velocity,
//                changes its counter and predicts again (O(grains of the body × neighbours)).
//   walls        a load-controlled wall with a mass M flies s(τ) = s + V τ + (P A/M) τ²/2
//                along its normal n between collisions (its tangential velocity imposed), so a
//                grain–wall clearance stays a quadratic; a collision gives it the impulse with
//                inverse mass n nᵀ/M (ed_collision.hpp). Its flight then changes for every
//                grain: each free grain's time to meet it is recomputed (one quadratic a grain,
//                O(n) a collision with the wall), the grains whose event was that wall are
//                predicted again, and the others take the wall as their event if it comes
//                first. Servo-controlled walls are refused (SceneError: no meaning for hard
//                grains).
//   loads        the impulses on every wall and body are summed over the interval
//                (reset_interval), with the angular impulse r × P − R n × P about a body's
//                centre; the boundary work 𝒲 sums −P·ū, ū the mean of the contact point's
//                velocity before and after the collision.
//
// Lees–Edwards shear (docs/theory/ed.md, "Lees–Edwards shear"; cell lists only): the images
// across the gradient axis sit at s ⊙ L + s_1 Δ(t) e_0 and move at s_1 γ̇ L_1 e_0, so pair
// flights stay linear; a grain of an edge row searches the sliding row's columns within one cell
// of its neighbourhood and no further than the time Δ takes to move one cell (a shear event,
// then it predicts again); a grain crossing the gradient face becomes its image (shifted by
// −Δ along x, its x velocity lowered by γ̇ L_1, the kinetic energy change the cell's work), and
// a collision with a sliding image sees its velocity jump, whose work −P·J is the cell's too.
//
// Failure (RunFailure): inelastic collapse (a grain's collision rate above the bound, tested on
// blocks of collapse_block collisions), an overlap beyond round-off (a missed collision), a
// non-finite impulse, or more events in one output interval than the watchdog allows. The engine
// is then left at the time of the event that failed, before its collision was applied: a valid
// state, which synchronise() can still report.
#include "core/method.hpp"
#include "solvers/ed/ed_aligned.hpp"
#include "solvers/ed/ed_cell_grid.hpp"
#include "solvers/ed/ed_collision.hpp"
#include "solvers/ed/ed_event_calendar.hpp"
#include "solvers/ed/ed_event_heap.hpp"
#include "solvers/ed/ed_model.hpp"
#include "solvers/ed/ed_neighbour_lists.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace grains::ed {

// What every prediction reads of a grain: 48 B in 2D, one 64-byte cache line in 3D.
template <int D>
struct alignas(D == 3 ? 64 : 16) Flight {
    Vec<D> x;      // position at the grain's clock t
    Vec<D> v;      // velocity at t
    double t;      // the grain's clock
    double radius; // d/2
};
static_assert(sizeof(Flight<2>) == 48 && sizeof(Flight<3>) == 64);

enum class EventKind : std::uint8_t { none, grain, wall, crossing, rebuild, breakpoint, shear };

struct Event {
    std::uint32_t partner = 0;         // grain, or wall index
    std::uint32_t partner_counter = 0; // the partner grain's counter when the event was predicted
    EventKind kind = EventKind::none;
    std::uint8_t face = 0; // crossing: 2 a + 1 upwards along axis a, 2 a downwards
};

// A collision kept for the frame of its output interval.
template <int D>
struct CollisionRecord {
    std::uint32_t i = 0;
    std::uint32_t j = 0; // body: grain, or n + w for wall w
    std::array<std::int32_t, D> shift{};
    bool sliding = false;
    Vec<D> normal = Vec<D>::Zero();  // from i to j
    Vec<D> impulse = Vec<D>::Zero(); // on j
};

struct EdCounts {
    std::uint64_t events = 0;           // every event taken from the calendar
    std::uint64_t collisions = 0;       // grain–grain (fixed grains included)
    std::uint64_t wall_collisions = 0;  // grain–wall
    std::uint64_t tc_elastic = 0;       // collisions made elastic by the TC model
    std::uint64_t stale = 0;            // events found stale (partner's counter changed)
    std::uint64_t crossings = 0;        // cell crossings (cell lists)
    std::uint64_t rebuilds = 0;         // neighbour-list rebuilds (neighbour lists)
    std::uint64_t grain_collisions = 0; // Σ over free grains of their collisions
    std::uint64_t shear_checks = 0;     // Lees–Edwards: stencils renewed as the rows slid
};

// The calendar ed runs with: the 4-ary heap, as fast as the calendar queue at 10⁴ and 10⁵ grains
// and faster at 10⁶ (docs/theory/ed.md, "Event calendar"); -DGRAINS_ED_CALENDAR_QUEUE builds
// ed with the calendar queue, for that comparison.
#ifdef GRAINS_ED_CALENDAR_QUEUE
using Calendar = EventCalendar;
#else
using Calendar = EventHeap;
#endif

template <int D>
class EdEngine {
  public:
    EdEngine(const Scene<D>& scene, const EdModel<D>& model);

    // Sets every grain from scene.initial at t = 0, builds the cells (and lists), predicts.
    void start();
    // Takes every event at t ≤ until from the calendar. Throws RunFailure (see above). Returns
    // early, at time() < until, when the stop flag is set (checked every 1024 events).
    void run_until(double until);
    bool stopped() const { return stopped_; }
    // Positions, velocities, spins, orientations, images and wall points at time t ≥ every
    // grain's clock (any t ≥ time()).
    void synchronise(double t, State<D>& out) const;

    double time() const { return now_; }
    const EdCounts& counts() const { return counts_; }
    double dissipated_energy() const { return dissipated_; }
    double boundary_work() const { return boundary_work_; }
    // Σ P of the collisions on wall w and on body b since the last reset_interval(), and the
    // angular impulse about body b's centre.
    const Vec<D>& wall_impulse(std::size_t w) const { return wall_impulse_[w]; }
    const Vec<D>& body_impulse(std::size_t b) const { return body_impulse_[b]; }
    const Spin<D>& body_angular_impulse(std::size_t b) const { return body_angular_impulse_[b]; }

    // Interval sums for the pressure: Σ ℓ·P over grain–grain collisions, and ∫ Σ m v² dt/2 of
    // the free grains, since the last reset_interval(); the latter integrated up to t.
    double virial_sum() const { return virial_; }
    double kinetic_integral(double t) const;
    // With a [cell] (docs/theory/ed.md, "Lees–Edwards shear"): Σ ℓ_1 P_0 over the grain–grain
    // collisions of the interval (the collisional part of σ_xy), and the integrals up to t of
    // the peculiar kinetic energy K_p = Σ m |v − u(x)|²/2 and of Σ m δv_0 δv_1 (δv = v − u(x))
    // of the free grains.
    double shear_virial_sum() const { return shear_virial_; }
    double peculiar_kinetic_integral(double t) const;
    double shear_kinetic_integral(double t) const;
    // The Lees–Edwards offset at time t, Δ ∈ [−L_0/2, L_0/2), and its wraps w (Δ_total =
    // γ̇ L_1 t = Δ + w L_0).
    double shear_offset(double t, std::int64_t& wraps) const;
    // The cell at time t: the box, γ̇ and the offset (no strain rates in ed).
    Cell<D> cell_at(double t) const;
    bool sheared() const { return sheared_; }
    // Starts a new interval at time t; the translational energy and momentum of the free grains
    // are reset from `state` (the synchronised state at t), which removes their round-off drift.
    void reset_interval(double t, const State<D>& state);

    // Collisions of the current interval kept for its frame, oldest first.
    template <class F>
    void for_each_record(F&& f) const {
        const std::size_t cap = records_.size();
        const std::size_t first = record_count_ < cap ? 0 : record_next_;
        for (std::size_t k = 0; k < record_count_; ++k) {
            f(records_[(first + k) % cap]);
        }
    }
    std::size_t record_count() const { return record_count_; }
    // Every collision of the interval is in the records (none pushed out of the ring).
    bool records_complete() const { return record_count_ == interval_collisions_; }

    // The cells and lists, in the engine's numbering: grain k there is scene grain
    // scene_index(k).
    const CellGrid<D>& grid() const { return grid_; }
    const NeighbourLists& lists() const { return lists_; }
    std::uint32_t scene_index(std::uint32_t k) const { return scene_index_[k]; }
    std::uint32_t engine_index(std::size_t grain) const { return slot_[grain]; }
    std::uint64_t renumberings() const { return renumberings_; }
    // Collisions of the scene's grain `grain` since the start (grains of imposed motion: 0; their
    // counter counts the changes of their flight).
    std::uint32_t collisions_of(std::size_t grain) const {
        return fixed_[slot_[grain]] ? 0 : counter_[slot_[grain]];
    }

    void set_progress(std::function<void(double)> progress) { progress_ = std::move(progress); }
    void set_stop(const std::atomic<int>* stop) { stop_ = stop; }

  private:
    // The event loop and every grain's first prediction, instantiated per (neighbour lists,
    // gravity, fixed grains) from the run-time flags.
    template <class F>
    void dispatch(F&& f);
    void predict_all();
    template <bool Lists, bool Gravity, bool Fixed>
    void loop(double until);
    template <bool Lists, bool Gravity, bool Fixed>
    void predict(std::uint32_t i);
    template <bool Gravity, bool Fixed>
    void advance(std::uint32_t i, double t);
    // Returns the massive body whose flight the collision changed, or −1.
    template <bool Fixed>
    std::int32_t collide(std::uint32_t i, std::uint32_t j);
    template <bool Lists, bool Gravity, bool Fixed>
    void body_moved(std::size_t b);
    // Returns whether the wall's flight changed (a massive wall).
    bool collide_wall(std::uint32_t i, std::uint32_t w);
    template <bool Lists, bool Gravity, bool Fixed>
    void wall_moved(std::uint32_t w, std::uint32_t collided);
    void change_segment(std::uint32_t i);
    void cross_face(std::uint32_t i, std::uint8_t face);
    void cross_gradient_face(std::uint32_t i, int period);
    template <bool Fixed>
    void rebuild_list(std::uint32_t i);
    double crossing_time(std::uint32_t i, const Vec<D>& a, std::uint8_t& face) const;

    void build_lists();
    void renumber();
    // The scene's name of a body: grain k as its scene index, a wall as "wall w".
    std::string body_name(std::uint32_t body) const;
    bool free_grain(std::uint32_t i) const { return !fixed_[i]; }
    void integrate_kinetic(double t);
    void integrate_shear(double t);
    // A free grain's terms of the shear sums: m |δv|²/2, m δv_0 v_1 and m v_1².
    std::array<double, 3> shear_terms(std::uint32_t i) const;
    void add_shear_terms(std::uint32_t i, double sign);
    void count_collision(std::uint32_t i);
    void record(std::uint32_t i, std::uint32_t j, const std::array<std::int32_t, D>& shift,
                const Vec<D>& normal, const Impact<D>& impact);
    void rotate_to(std::uint32_t i, double t);

    [[noreturn]] void fail_collapse(std::uint32_t i) const;
    [[noreturn]] void fail_overlap(std::uint32_t i, std::uint32_t body, double overlap) const;
    [[noreturn]] void fail_watchdog(std::uint32_t i, double until) const;
    [[noreturn]] void fail_impulse(std::uint32_t i, std::uint32_t body) const;
    std::string describe_cluster(std::uint32_t i) const;

    // A wall's flight (see above): p(t) = p₀ + u t + s(t) n, s(t) = s + V τ + A τ²/2, τ = t − t_w;
    // s, V, A are zero for a wall of imposed motion (u its velocity).
    struct WallFlight {
        Vec<D> tangential_velocity = Vec<D>::Zero(); // u
        double offset = 0.0;                         // s at t_w
        double normal_velocity = 0.0;                // V at t_w
        double acceleration = 0.0;                   // A = P A_w / M
        double inverse_mass = 0.0;                   // 1/M; 0: imposed motion
        double t = 0.0;                              // t_w
    };
    // A massive body's flight: V(t) = V + a (t − t_b), displacement X + V τ + a τ²/2, a = F_ext/M
    // on its force axes and 0 on its velocity axes (constant there: a schedule needs every axis
    // under velocity control); its inverse mass is diag(w), w = 1/M on force axes, 0 elsewhere.
    struct BodyFlight {
        Vec<D> displacement = Vec<D>::Zero(); // X at t_b
        Vec<D> velocity = Vec<D>::Zero();     // V at t_b
        Vec<D> acceleration = Vec<D>::Zero(); // a
        Vec<D> inverse_mass = Vec<D>::Zero(); // w
        double t = 0.0;                       // t_b
        bool massive = false;                 // some force axis
        bool isotropic = false;               // every axis a force axis: w = 1/M on all
    };
    void advance_body(std::size_t b);
    Vec<D> wall_point(std::uint32_t w, double t) const;
    Vec<D> wall_velocity(std::uint32_t w, double t) const;

    const Scene<D>& scene_;
    const EdModel<D>& model_;
    std::size_t n_ = 0;
    Vec<D> gravity_ = Vec<D>::Zero();
    bool any_fixed_ = false;
    Vec<D> period_ = Vec<D>::Zero();         // L_a on periodic axes, 0 elsewhere
    Vec<D> inverse_period_ = Vec<D>::Zero(); // 1/L_a on periodic axes, 0 elsewhere
    std::array<Vec<D>, 27> offset_{};        // s ⊙ L by shift code
    double half_skin_ = 0.0;                 // shell radius of the lists

    // Lees–Edwards shear (docs/theory/ed.md, "Lees–Edwards shear"): γ̇, the images' speed
    // γ̇ L_1 across the gradient axis, the margin of a sliding row's stencil (one cell along
    // axis 0) and the time the rows take to slide by it.
    bool sheared_ = false;
    bool cell_sums_ = false; // a [cell]: the shear sums are kept
    double shear_rate_ = 0.0;
    double shear_speed_ = 0.0;
    double shear_margin_ = 0.0;
    double shear_horizon_ = std::numeric_limits<double>::infinity();
    double gradient_centre_ = 0.0; // c_1

    // Per grain (n): the hot flight records, the counters, the scheduled events.
    std::vector<Flight<D>, CacheAligned<Flight<D>>> flight_;
    std::vector<std::uint32_t> counter_; // collisions of each free grain (fixed grains: 0)
    std::vector<Event> event_;
    Calendar calendar_;
    // Per grain, read by collisions only.
    std::vector<Spin<D>> spin_;
    std::vector<Orientation<D>> orientation_;
    std::vector<double> orientation_time_; // clock of the orientation (it turns at spin_)
    std::vector<double> inverse_mass_;     // 0 for fixed grains
    std::vector<double> inverse_inertia_;
    std::vector<double> mass_;
    std::vector<std::uint8_t> fixed_;
    std::vector<ImageCount<D>> image_;
    std::vector<double> last_collision_;      // TC model: time of the grain's previous collision
    std::vector<double> block_start_;         // collapse test: start of the current block
    std::vector<std::uint32_t> last_partner_; // body of the last collision (diagnostics)
    // Per grain, read by the Fixed instantiation only: the acceleration of a grain of imposed
    // motion (a body's on its current segment, 0 for a fixed grain), and its body (−1: none).
    std::vector<Vec<D>> boundary_acceleration_;
    std::vector<std::int32_t> body_of_;
    std::vector<Vec<D>> arm_; // (n) r_i about its body's centre (BoundaryMotion::arm)

    std::vector<WallFlight> wall_;           // (walls)
    std::vector<BodyFlight> body_;           // (bodies)
    std::vector<std::uint32_t> body_first_;  // (bodies + 1) into body_grains_
    std::vector<std::uint32_t> body_grains_; // the bodies' grains, scene indices
    bool any_massive_wall_ = false;
    std::vector<Vec<D>> wall_impulse_;          // (walls) interval sums
    std::vector<Vec<D>> body_impulse_;          // (bodies)
    std::vector<Spin<D>> body_angular_impulse_; // (bodies)

    // The numbering: engine grain k is scene grain scene_index_[k], scene grain g is engine grain
    // slot_[g].
    std::vector<std::uint32_t> scene_index_;
    std::vector<std::uint32_t> slot_;
    std::uint64_t next_renumber_ = 0; // event count at which to renumber next
    std::uint64_t renumberings_ = 0;

    CellGrid<D> grid_;           // grains by position (cell lists) or by list centre
    std::vector<Vec<D>> centre_; // (n) list centres (neighbour lists)
    NeighbourLists lists_;

    double now_ = 0.0;
    EdCounts counts_;
    double dissipated_ = 0.0;
    double boundary_work_ = 0.0;

    // Interval sums (pressure).
    double virial_ = 0.0;
    double kinetic_ = 0.0;             // Σ m v²/2 of the free grains at time kinetic_time_
    Vec<D> momentum_ = Vec<D>::Zero(); // Σ m v of the free grains at kinetic_time_
    double free_mass_ = 0.0;
    double kinetic_time_ = 0.0;
    double kinetic_integral_ = 0.0; // ∫ Σ m v²/2 dt since the interval started
    // Shear sums of the free grains at shear_time_ (a [cell] only): K_p, A = Σ m δv_0 v_1,
    // B = Σ m v_1², and the integrals of K_p and A; between events dK_p/dt = −γ̇ A and
    // dA/dt = −γ̇ B (no gravity under shear), B constant.
    double shear_virial_ = 0.0;
    double peculiar_ = 0.0;
    double shear_moment_ = 0.0;
    double vertical_ = 0.0;
    double shear_time_ = 0.0;
    double peculiar_integral_ = 0.0;
    double shear_integral_ = 0.0;

    std::vector<CollisionRecord<D>> records_; // ring of model.frame_collisions
    std::size_t record_next_ = 0;
    std::size_t record_count_ = 0;
    std::size_t interval_collisions_ = 0; // collisions of the interval, kept or not

    std::function<void(double)> progress_;
    const std::atomic<int>* stop_ = nullptr;
    bool stopped_ = false;
};

extern template class EdEngine<2>;
extern template class EdEngine<3>;

} // namespace grains::ed
