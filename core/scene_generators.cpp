#include "core/scene_generators.hpp"

#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/placement_grid.hpp"
#include "core/scene_limits.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>

namespace grains {

namespace {

// splitmix64 (Steele, Lea & Flood 2014): spreads a seed and a stream index over 64 bits, so that
// neighbouring seeds or generators start the engine in unrelated states.
std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

} // namespace

SceneRandom::SceneRandom(std::uint64_t seed, std::uint64_t stream)
    : engine_(splitmix64(splitmix64(seed) ^ stream)) {}

double SceneRandom::normal() {
    double sum = 0.0;
    for (int k = 0; k < 12; ++k) {
        sum += uniform();
    }
    return sum - 6.0;
}

namespace {

const char* axis_letter(int a) {
    return a == 0 ? "x" : a == 1 ? "y" : "z";
}

std::string text_of(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

// The region a random assembly or a lattice fills: [lower, upper], inside the box. On a
// periodic axis it spans in full ("wrap"), grains are placed across the seam; on the others
// every grain lies inside it.
template <int D>
struct Region {
    Vec<D> lower = Vec<D>::Zero();
    Vec<D> upper = Vec<D>::Zero();
    std::array<bool, D> wrap{};

    double volume() const {
        double v = 1.0;
        for (int a = 0; a < D; ++a) {
            v *= upper[a] - lower[a];
        }
        return v;
    }
};

template <int D>
Region<D> read_region(TomlFields& f, const Box<D>& box) {
    Region<D> region;
    if (box.defined) {
        region.lower = f.vector<D>("lower", box.lower);
        region.upper = f.vector<D>("upper", box.upper);
    } else {
        region.lower = f.vector<D>("lower");
        region.upper = f.vector<D>("upper");
    }
    for (int a = 0; a < D; ++a) {
        if (!(region.upper[a] > region.lower[a])) {
            f.fail("upper",
                   std::string("must exceed lower on every axis (axis ") + axis_letter(a) + ")");
        }
        if (!box.defined) {
            continue;
        }
        for (const char* key : {"lower", "upper"}) {
            const double x = key[0] == 'l' ? region.lower[a] : region.upper[a];
            if (!(x >= box.lower[a] && x <= box.upper[a])) {
                f.fail(key, std::string("the region must lie in the box: on axis ") +
                                axis_letter(a) + " within [" + text_of(box.lower[a]) + ", " +
                                text_of(box.upper[a]) + "]");
            }
        }
        region.wrap[a] =
            box.periodic[a] && region.lower[a] == box.lower[a] && region.upper[a] == box.upper[a];
    }
    return region;
}

// Diameters uniform in d (1 ± spread), or drawn from a list with number fractions.
struct DiameterLaw {
    double diameter = 0.0;
    double spread = 0.0;
    std::vector<double> choices;    // empty: the uniform law
    std::vector<double> cumulative; // of the normalised fractions

    double smallest() const {
        return choices.empty() ? diameter * (1.0 - spread)
                               : *std::min_element(choices.begin(), choices.end());
    }
    double largest() const {
        return choices.empty() ? diameter * (1.0 + spread)
                               : *std::max_element(choices.begin(), choices.end());
    }
    double draw(SceneRandom& random) const {
        const double u = random.uniform();
        if (choices.empty()) {
            return diameter * (1.0 + spread * (2.0 * u - 1.0));
        }
        const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
        return choices[std::min<std::size_t>(it - cumulative.begin(), choices.size() - 1)];
    }
};

DiameterLaw read_diameters(TomlFields& f, double default_spread) {
    DiameterLaw law;
    if (!f.has("diameters")) {
        law.diameter = f.number("diameter", Range::positive());
        law.spread = f.number("spread", {0.0, 1.0, false, true}, default_spread);
        if (f.has("fractions")) {
            f.raw("fractions");
            f.fail("fractions", "go with a list of diameters (diameters = [...])");
        }
        return law;
    }
    for (const char* key : {"diameter", "spread"}) {
        if (f.has(key)) {
            f.raw(key);
            f.fail(key, "replaced by diameters = [...]: give one of them");
        }
    }
    const toml::node* node = f.raw("diameters");
    const std::size_t n = node->is_array() ? node->as_array()->size() : 0;
    if (n == 0) {
        f.fail("diameters", "expected a nonempty array of diameters > 0");
    }
    law.choices = f.numbers("diameters", n);
    for (double d : law.choices) {
        if (!(d > 0.0 && std::isfinite(d))) {
            f.fail("diameters", "every diameter must be finite and > 0");
        }
    }
    std::vector<double> fractions = f.numbers("fractions", n, std::vector<double>(n, 1.0));
    double total = 0.0;
    for (double x : fractions) {
        if (!(x >= 0.0 && std::isfinite(x))) {
            f.fail("fractions", "number fractions must be finite and ≥ 0");
        }
        total += x;
    }
    if (!(total > 0.0 && std::isfinite(total))) {
        f.fail("fractions", "number fractions must have a finite sum > 0");
    }
    double running = 0.0;
    for (double x : fractions) {
        running += x;
        law.cumulative.push_back(running / total);
    }
    return law;
}

// Initial velocities: zero, or a gas of zero total momentum with a given granular temperature
// T = Σ m |v|² / (D n) or r.m.s. speed √(Σ |v|² / n).
struct VelocityLaw {
    enum class Kind { zero, temperature, rms_speed } kind = Kind::zero;
    double value = 0.0;
};

VelocityLaw read_velocities(TomlFields& f) {
    VelocityLaw law;
    if (f.has("temperature") && f.has("rms_speed")) {
        f.raw("rms_speed");
        f.fail("rms_speed", "give one of temperature and rms_speed");
    }
    if (f.has("temperature")) {
        law.kind = VelocityLaw::Kind::temperature;
        law.value = f.number("temperature", Range::non_negative());
    } else if (f.has("rms_speed")) {
        law.kind = VelocityLaw::Kind::rms_speed;
        law.value = f.number("rms_speed", Range::non_negative());
    }
    return law;
}

template <int D>
void set_velocities(Scene<D>& scene, std::size_t first, const VelocityLaw& law, SceneRandom& random,
                    TomlFields& f) {
    const std::size_t n = scene.grain_count() - first;
    if (law.kind == VelocityLaw::Kind::zero || law.value == 0.0 || n == 0) {
        return;
    }
    const char* key = law.kind == VelocityLaw::Kind::temperature ? "temperature" : "rms_speed";
    if (n < 2) {
        f.fail(key, "a gas of zero total momentum needs at least 2 grains");
    }
    const auto& m = scene.grains.mass;
    auto& v = scene.initial.velocity;
    Vec<D> momentum = Vec<D>::Zero();
    double mass = 0.0;
    for (std::size_t i = first; i < first + n; ++i) {
        for (int a = 0; a < D; ++a) {
            v[i][a] = random.normal();
        }
        momentum += m[i] * v[i];
        mass += m[i];
    }
    const Vec<D> drift = momentum / mass;
    double sum = 0.0; // Σ m |v|² or Σ |v|²
    for (std::size_t i = first; i < first + n; ++i) {
        v[i] -= drift;
        sum += (law.kind == VelocityLaw::Kind::temperature ? m[i] : 1.0) * v[i].squaredNorm();
    }
    const double target = law.kind == VelocityLaw::Kind::temperature
                              ? law.value * D * static_cast<double>(n)
                              : law.value * law.value * static_cast<double>(n);
    const double scale = std::sqrt(target / sum);
    for (std::size_t i = first; i < first + n; ++i) {
        v[i] *= scale;
        const double energy = 0.5 * m[i] * v[i].squaredNorm();
        if (!std::isfinite(energy) || !std::isfinite(scale)) {
            f.fail(key, "gives a grain a kinetic energy that overflows (" + text_of(energy) + ")");
        }
    }
}

// Mass and moment of inertia must be finite and > 0 for every diameter the law can give.
template <int D>
void check_masses(TomlFields& f, double smallest, double largest, double density) {
    for (double d : {smallest, largest}) {
        const double m = grain_mass<D>(d, density);
        const double inertia = grain_inertia<D>(m, d);
        if (!(m > 0.0 && std::isfinite(m) && inertia > 0.0 && std::isfinite(inertia))) {
            f.fail("density", "with diameter " + text_of(d) + " gives a mass of " + text_of(m) +
                                  " and a moment of inertia of " + text_of(inertia) +
                                  ": both must be finite and > 0");
        }
    }
}

void check_count(TomlFields& f, std::string_view key, double count, std::size_t present) {
    if (!(count + static_cast<double>(present) <= max_scene_grains)) {
        f.fail(key, "asks for " + text_of(count) + " grains (the scene holds " +
                        std::to_string(present) + "): a scene holds at most " +
                        text_of(max_scene_grains) +
                        " grains (docs/scene-file.md, \"Input limits\")");
    }
}

template <int D>
double largest_present(const Scene<D>& scene) {
    double d = 0.0;
    for (double x : scene.grains.diameter) {
        d = std::max(d, x);
    }
    return d;
}

// A grid holding the scene's grains around [lower, upper], for grains up to `largest` wide.
template <int D>
PlacementGrid<D> grid_of(const Scene<D>& scene, const Vec<D>& lower, const Vec<D>& upper,
                         double largest, std::size_t expected) {
    const double reach = std::max(largest, largest_present(scene));
    PlacementGrid<D> grid(scene.box, scene.walls, lower, upper, reach,
                          expected + scene.grain_count());
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        grid.insert(scene.initial.position[i], scene.grains.diameter[i]);
    }
    return grid;
}

// The next integer point of [0, extent) in the order of axis 0 fastest; false after the last.
template <int D>
bool next_index(std::array<std::int64_t, D>& i, const std::array<std::int64_t, D>& extent) {
    for (int a = 0; a < D; ++a) {
        if (++i[a] < extent[a]) {
            return true;
        }
        i[a] = 0;
    }
    return false;
}

template <int D>
void wrap_into_box(const Box<D>& box, Vec<D>& x) {
    ImageCount<D> image;
    image.setZero();
    box.wrap(x, image);
}

template <int D>
GeneratedGrains random_assembly(Scene<D>& scene, TomlFields& f, SceneRandom& random) {
    const double density = f.number("density", Range::positive());
    const DiameterLaw law = read_diameters(f, 0.2);
    const Region<D> region = read_region<D>(f, scene.box);
    if (f.has("count") == f.has("solid_fraction")) {
        f.fail_table("give one of count (the solid fraction of the region follows) and "
                     "solid_fraction (the count follows)");
    }
    const bool by_fraction = f.has("solid_fraction");
    const double fraction = f.number("solid_fraction", Range::open(0.0, 1.0), 0.0);
    const std::int64_t count = f.integer("count", 1, std::numeric_limits<std::int64_t>::max(), 0);
    const std::int64_t attempts = f.integer("max_attempts", 1, 1'000'000'000, 100000);
    const VelocityLaw velocities = read_velocities(f);
    f.finish();
    check_masses<D>(f, law.smallest(), law.largest(), density);
    for (int a = 0; a < D; ++a) {
        if (!region.wrap[a] && !(region.upper[a] - region.lower[a] >= law.largest())) {
            f.fail("upper", std::string("the region is thinner than the largest diameter ") +
                                text_of(law.largest()) + " on axis " + axis_letter(a));
        }
    }

    // The diameters: `count` of them, or as many as bring Σ v within half a grain of Φ V
    // (add the next while Σ v + v_next/2 ≤ Φ V): |Σ v − Φ V| ≤ v_max / 2.
    const double volume = region.volume();
    const char* size_key = by_fraction ? "solid_fraction" : "count";
    if (by_fraction) {
        check_count(f, size_key, fraction * volume / grain_volume<D>(law.smallest()),
                    scene.grain_count());
    } else {
        check_count(f, size_key, static_cast<double>(count), scene.grain_count());
    }
    std::vector<double> diameters;
    double solid = 0.0;
    while (true) {
        if (!by_fraction && diameters.size() == static_cast<std::size_t>(count)) {
            break;
        }
        const double d = law.draw(random);
        if (by_fraction && solid + 0.5 * grain_volume<D>(d) > fraction * volume) {
            break;
        }
        diameters.push_back(d);
        solid += grain_volume<D>(d);
    }
    // Largest first: the large grains find room while the region is empty (RSA reaches
    // denser packings so).
    std::sort(diameters.begin(), diameters.end(), std::greater<>());

    PlacementGrid<D> grid =
        grid_of(scene, region.lower, region.upper, law.largest(), diameters.size());
    // The room left, in cells of side d_min/(2√D) (diagonal d_min/2, below every exclusion
    // radius (d_i + d_min)/2), about 13 a grain in 2D and 56 in 3D at RSA's fractions; beyond
    // 64 a grain or 3·10⁷ in all, tries are drawn over the whole region instead.
    const double d_min = law.smallest();
    OpenCells<D> room(region.lower, region.upper, region.wrap, d_min / (2.0 * std::sqrt(double(D))),
                      0.5 * d_min,
                      std::min(3e7, 64.0 * static_cast<double>(diameters.size()) + 4096.0));
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        room.cover(scene.initial.position[i], 0.5 * (scene.grains.diameter[i] + d_min));
    }
    const auto uniform = [&random] { return random.uniform(); };
    const std::size_t first = scene.grain_count();
    double placed = 0.0;
    for (std::size_t k = 0; k < diameters.size(); ++k) {
        const double d = diameters[k];
        Vec<D> x;
        bool free = false;
        for (std::int64_t t = 0; t < attempts && !free; ++t) {
            if (room.usable() && room.open() == 0) {
                break; // saturated: no room left for any grain of the law
            }
            bool inside = true;
            if (room.usable()) {
                x = room.draw(uniform);
                for (int a = 0; a < D; ++a) {
                    inside = inside && (region.wrap[a] || (x[a] >= region.lower[a] + 0.5 * d &&
                                                           x[a] <= region.upper[a] - 0.5 * d));
                }
            } else {
                for (int a = 0; a < D; ++a) {
                    const double lo = region.wrap[a] ? region.lower[a] : region.lower[a] + 0.5 * d;
                    const double span = region.wrap[a] ? region.upper[a] - region.lower[a]
                                                       : region.upper[a] - region.lower[a] - d;
                    x[a] = lo + random.uniform() * span;
                }
            }
            free = inside && !grid.overlaps(x, d, 0.0);
        }
        if (!free) {
            std::ostringstream why;
            why << "random sequential addition placed " << k << " of " << diameters.size()
                << " grains (solid fraction " << placed / volume << " of the region, target "
                << solid / volume << ") before a grain found no room ("
                << (room.usable() && room.open() == 0
                        ? "none left"
                        : "max_attempts = " + std::to_string(attempts) + " tries")
                << "). RSA saturates (equal grains jam near 0.547 in 2D, 0.38 in 3D): "
                   "generate a dilute gas and compress it with a stress-controlled [cell] "
                   "(docs/theory/boundaries.md, \"Periodic cell\")";
            f.fail(size_key, why.str());
        }
        wrap_into_box(scene.box, x);
        grid.insert(x, d);
        room.cover(x, 0.5 * (d + d_min));
        placed += grain_volume<D>(d);
        add_grain<D>(scene, x, Vec<D>::Zero(), d, density);
    }
    set_velocities(scene, first, velocities, random, f);
    return {"random", first, diameters.size(), placed / volume, -1};
}

// Lattice sites are the points lower + i ⊙ step (i integer) with, for the centred lattices,
// Σ i even: hexagonal on the grid (a/2, a√3/2), fcc on the cubic grid of step a/√2 (a the
// nearest-neighbour distance).
template <int D>
struct LatticeShape {
    Vec<D> step;
    bool centred = false; // keep the sites with Σ i even
};

template <int D>
GeneratedGrains lattice(Scene<D>& scene, TomlFields& f, SceneRandom& random) {
    const std::vector<std::string> kinds = D == 2 ? std::vector<std::string>{"square", "hexagonal"}
                                                  : std::vector<std::string>{"cubic", "fcc"};
    const std::string kind = f.choice("lattice", kinds);
    const double diameter = f.number("diameter", Range::positive());
    const double density = f.number("density", Range::positive());
    const double spacing = f.number("spacing", Range::positive(), diameter);
    if (spacing < diameter) {
        f.fail("spacing", "must be at least the diameter " + text_of(diameter) +
                              " (nearest sites are `spacing` apart)");
    }
    const double perturbation = f.number("perturbation", {0.0, 0.5, false, true}, 0.0);
    // Each coordinate moves by at most p a: two sites a apart stay at least a − 2√D p a apart.
    const double room = (spacing - diameter) / (2.0 * std::sqrt(double(D)) * spacing);
    if (perturbation > room) {
        f.fail("perturbation", "must be at most (spacing − diameter)/(2√D spacing) = " +
                                   text_of(room) + ", or perturbed grains could overlap");
    }
    LatticeShape<D> shape;
    shape.step = Vec<D>::Constant(spacing);
    if (kind == "hexagonal") {
        shape.step[0] = spacing / 2;
        shape.step[1] = spacing * std::sqrt(3.0) / 2;
        shape.centred = true;
    } else if (kind == "fcc") {
        shape.step = Vec<D>::Constant(spacing / std::sqrt(2.0));
        shape.centred = true;
    }
    const double margin = 0.5 * diameter + perturbation * spacing;
    const bool by_counts = f.has("counts");
    Region<D> region;
    Vec<D> origin;
    std::array<std::int64_t, D> extent{};
    if (by_counts) {
        for (const char* key : {"lower", "upper"}) {
            if (f.has(key)) {
                f.raw(key);
                f.fail(key, "a lattice is given by counts (with origin) or by a region: give one");
            }
        }
        const std::vector<double> counts = f.numbers("counts", D);
        const Vec<D> corner = scene.box.defined ? scene.box.lower : Vec<D>::Zero();
        origin = f.vector<D>("origin", (corner.array() + margin).matrix());
        for (int a = 0; a < D; ++a) {
            if (!(counts[a] >= 1.0 && counts[a] <= max_scene_grains &&
                  counts[a] == std::floor(counts[a]))) {
                f.fail("counts", "expected integers in [1, " + text_of(max_scene_grains) + "]");
            }
            // Sites per row: a centred lattice has one every other grid point along its rows.
            extent[a] = static_cast<std::int64_t>(counts[a]) * (shape.centred && a != 1 ? 2 : 1);
        }
        if (kind == "fcc") {
            extent[1] *= 2;
        }
    } else {
        if (f.has("origin")) {
            f.raw("origin");
            f.fail("origin", "goes with counts: a lattice filling a region starts at its corner");
        }
        region = read_region<D>(f, scene.box);
        for (int a = 0; a < D; ++a) {
            const double span = region.upper[a] - region.lower[a];
            origin[a] =
                region.wrap[a] ? region.lower[a] + 0.5 * shape.step[a] : region.lower[a] + margin;
            // Sites at origin + i h within the region (a hair of round-off allowed at the end).
            const double room_a = region.wrap[a] ? span - 0.5 * shape.step[a] : span - 2 * margin;
            const double k = std::floor(room_a / shape.step[a] * (1.0 + 1e-12)) + 1.0;
            if (!(k >= 1.0)) {
                f.fail("upper", "the region holds no site on axis " + std::string(axis_letter(a)) +
                                    " (its width is below the diameter)");
            }
            extent[a] = static_cast<std::int64_t>(std::min(k, 2.0 * max_scene_grains));
        }
    }
    const VelocityLaw velocities = read_velocities(f);
    f.finish();
    check_masses<D>(f, diameter, diameter, density);
    double points = 1.0;
    for (int a = 0; a < D; ++a) {
        points *= static_cast<double>(extent[a]);
    }
    check_count(f, by_counts ? "counts" : "upper", shape.centred ? points / 2 : points,
                scene.grain_count());

    Vec<D> last = origin;
    for (int a = 0; a < D; ++a) {
        last[a] += static_cast<double>(extent[a] - 1) * shape.step[a];
    }
    const Vec<D> below = (origin.array() - spacing).matrix();
    const Vec<D> above = (last.array() + spacing).matrix();
    PlacementGrid<D> grid =
        grid_of(scene, below, above, diameter, static_cast<std::size_t>(points));
    const std::size_t first = scene.grain_count();
    std::array<std::int64_t, D> i{};
    while (true) {
        std::int64_t parity = 0;
        Vec<D> x;
        for (int a = 0; a < D; ++a) {
            parity += i[a];
            x[a] = origin[a] + static_cast<double>(i[a]) * shape.step[a];
        }
        if (!shape.centred || parity % 2 == 0) {
            for (int a = 0; a < D && perturbation > 0.0; ++a) {
                x[a] += (2.0 * random.uniform() - 1.0) * perturbation * spacing;
            }
            wrap_into_box(scene.box, x);
            if (grid.overlaps(x, diameter, overlap_tolerance)) {
                std::ostringstream why;
                why << "site " << scene.grain_count() - first << " at (";
                for (int a = 0; a < D; ++a) {
                    why << (a ? ", " : "") << x[a];
                }
                why << ") overlaps a grain or a wall already there, or a site across a periodic "
                       "axis (a period that is not a multiple of the lattice's)";
                f.fail_table(why.str());
            }
            grid.insert(x, diameter);
            add_grain<D>(scene, x, Vec<D>::Zero(), diameter, density);
        }
        if (!next_index<D>(i, extent)) {
            break;
        }
    }
    set_velocities(scene, first, velocities, random, f);
    const std::size_t n = scene.grain_count() - first;
    const double fraction =
        by_counts ? std::numeric_limits<double>::quiet_NaN()
                  : static_cast<double>(n) * grain_volume<D>(diameter) / region.volume();
    return {"lattice", first, n, fraction, -1};
}

template <int D>
GeneratedGrains rough_wall(Scene<D>& scene, TomlFields& f, SceneRandom& random) {
    const Box<D>& box = scene.box;
    if (!box.defined) {
        f.fail_table("a rough wall lies along the periodic axes of a [box]: this scene has none");
    }
    int across = -1; // the one axis of the box that is not periodic, or D if there are more
    for (int a = 0; a < D; ++a) {
        across = box.periodic[a] ? across : (across < 0 ? a : D);
    }
    if ((across < 0 || across == D) && !f.has("axis")) {
        f.fail_table("needs axis (its normal): the box has no single non-periodic axis");
    }
    const int axis = static_cast<int>(f.integer("axis", 0, D - 1, across));
    for (int a = 0; a < D; ++a) {
        if (a != axis && !(box.defined && box.periodic[a])) {
            f.fail_table(std::string("a rough wall lies along the periodic axes of a [box]: "
                                     "every axis but its normal (axis = ") +
                         axis_letter(axis) + ") must be periodic, and " + axis_letter(a) +
                         " is not");
        }
    }
    const double height = f.number("height", Range::any());
    const double diameter = f.number("diameter", Range::positive());
    const double spread = f.number("spread", {0.0, 1.0, false, true}, 0.0);
    const double spacing = f.number("spacing", Range::positive(), diameter);
    const double density = f.number("density", Range::positive());
    Body<D> body = read_body_drive<D>(f);
    f.finish();
    check_masses<D>(f, diameter * (1.0 - spread), diameter * (1.0 + spread), density);

    // Along each periodic axis a whole number of grains, round(L / spacing), evenly spaced.
    std::array<std::int64_t, D> extent{};
    Vec<D> step = Vec<D>::Zero();
    double total = 1.0;
    for (int a = 0; a < D; ++a) {
        extent[a] = 1;
        if (a == axis) {
            continue;
        }
        const double L = box.upper[a] - box.lower[a];
        const double k = std::max(1.0, std::round(L / spacing));
        check_count(f, "spacing", total * k, scene.grain_count());
        total *= k;
        extent[a] = static_cast<std::int64_t>(k);
        step[a] = L / k;
        if (diameter * (1.0 + spread) > step[a] * (1.0 + overlap_tolerance)) {
            f.fail("spacing", "gives " + text_of(k) + " grains " + text_of(step[a]) +
                                  " apart along " + axis_letter(a) +
                                  " (a whole number in the period " + text_of(L) +
                                  "): below the largest diameter d (1 + spread) = " +
                                  text_of(diameter * (1.0 + spread)) + ", they would overlap");
        }
    }
    Vec<D> lower = box.lower;
    Vec<D> upper = box.upper;
    lower[axis] = height - diameter;
    upper[axis] = height + diameter;
    PlacementGrid<D> grid =
        grid_of(scene, lower, upper, diameter * (1.0 + spread), static_cast<std::size_t>(total));
    const std::size_t first = scene.grain_count();
    const auto index = static_cast<std::int32_t>(scene.bodies.size());
    std::array<std::int64_t, D> i{};
    while (true) {
        Vec<D> x;
        for (int a = 0; a < D; ++a) {
            x[a] = a == axis ? height : box.lower[a] + (static_cast<double>(i[a]) + 0.5) * step[a];
        }
        const double d = diameter * (1.0 + spread * (2.0 * random.uniform() - 1.0));
        if (grid.overlaps(x, d, overlap_tolerance)) {
            f.fail("height", "puts a grain of the wall on a grain or a wall already there");
        }
        grid.insert(x, d);
        add_grain<D>(scene, x, Vec<D>::Zero(), d, density);
        scene.grains.body.back() = index;
        if (!next_index<D>(i, extent)) {
            break;
        }
    }
    scene.bodies.push_back(std::move(body));
    return {"rough_wall", first, scene.grain_count() - first,
            std::numeric_limits<double>::quiet_NaN(), index};
}

} // namespace

template <int D>
void read_generators(Scene<D>& scene, const toml::array* tables, const std::string& path,
                     std::string_view text) {
    if (tables == nullptr) {
        return;
    }
    for (std::size_t k = 0; k < tables->size(); ++k) {
        TomlFields f(*tables->get(k)->as_table(), "[[generate]] " + std::to_string(k), path, text);
        const std::string kind = f.choice("kind", {"random", "lattice", "rough_wall"});
        SceneRandom random(scene.seed, k);
        if (kind == "random") {
            scene.generated.push_back(random_assembly<D>(scene, f, random));
        } else if (kind == "lattice") {
            scene.generated.push_back(lattice<D>(scene, f, random));
        } else {
            scene.generated.push_back(rough_wall<D>(scene, f, random));
        }
    }
}

template void read_generators<2>(Scene<2>&, const toml::array*, const std::string&,
                                 std::string_view);
template void read_generators<3>(Scene<3>&, const toml::array*, const std::string&,
                                 std::string_view);

} // namespace grains
