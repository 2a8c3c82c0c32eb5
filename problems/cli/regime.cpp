#include "problems/cli/regime.hpp"

#include "problems/cli/report_text.hpp"

#include <algorithm>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

RegimeNumber inertial(const RegimeInputs& in) {
    RegimeNumber n{"I", RegimeInputs::unknown, in.dimension == 3 ? "γ̇ √(m/(P d))" : "γ̇ √(m/P)", ""};
    if (!std::isfinite(in.shear_rate)) {
        n.note = in.shear_source;
    } else if (!std::isfinite(in.pressure)) {
        n.note = in.pressure_source;
    } else if (!(in.mean_mass > 0.0) || !(in.mean_diameter > 0.0)) {
        n.note = "no free grain";
    } else {
        const double scale = in.dimension == 3 ? in.pressure * in.mean_diameter : in.pressure;
        n.value = in.shear_rate * std::sqrt(in.mean_mass / scale);
        n.note = "γ̇ = " + g(in.shear_rate) + " (" + in.shear_source + "), P = " + g(in.pressure) +
                 " (" + in.pressure_source + "), m = " + g(in.mean_mass) +
                 (in.dimension == 3 ? ", d = " + g(in.mean_diameter) : std::string());
    }
    return n;
}

RegimeNumber stiffness(const RegimeInputs& in) {
    RegimeNumber n{"κ", RegimeInputs::unknown, "", ""};
    if (in.law == StiffnessLaw::none) {
        n.value = std::numeric_limits<double>::infinity();
        n.formula = "∞";
        n.note = "no stiffness given: rigid grains (cd, ed)";
        return n;
    }
    if (in.law == StiffnessLaw::hertz) {
        n.formula = in.dimension == 3 ? "(E/P)^(2/3)" : "(E d/P)^(2/3) (Hertz used in 2D)";
    } else {
        n.formula = in.dimension == 3 ? "K_N/(P d)" : "K_N/P";
    }
    if (!std::isfinite(in.pressure)) {
        n.note = in.pressure_source;
        return n;
    }
    const double d = in.mean_diameter;
    if (in.law == StiffnessLaw::hertz) {
        const double ratio = in.youngs_modulus / in.pressure * (in.dimension == 3 ? 1.0 : d);
        n.value = std::pow(ratio, 2.0 / 3.0);
    } else {
        n.value = in.kn / (in.pressure * (in.dimension == 3 ? d : 1.0));
    }
    n.note = "P = " + g(in.pressure) + " (" + in.pressure_source + ")";
    return n;
}

RegimeNumber cohesion(const RegimeInputs& in) {
    RegimeNumber n{"η", RegimeInputs::unknown, "γ²/(K_N P)", ""};
    if (in.cohesion <= 0.0) {
        n.note = "no cohesion (γ = 0)";
    } else if (in.law != StiffnessLaw::linear) {
        n.note = "the 2D model needs the linear law's K_N";
    } else if (!std::isfinite(in.pressure)) {
        n.note = in.pressure_source;
    } else {
        n.value = in.cohesion * in.cohesion / (in.kn * in.pressure);
        n.note = "γ = " + g(in.cohesion);
    }
    return n;
}

RegimeNumber cohesion_force(const RegimeInputs& in) {
    const bool three = in.dimension == 3;
    RegimeNumber n{"F_0/(P d^(D−1))", RegimeInputs::unknown, three ? "F_0/(P d²)" : "F_0/(P d)",
                   ""};
    if (in.cohesion_force <= 0.0) {
        n.note = "no attraction of rigid grains (F_0 = 0)";
    } else if (!std::isfinite(in.pressure)) {
        n.note = in.pressure_source;
    } else {
        n.value = in.cohesion_force / (in.pressure * std::pow(in.mean_diameter, three ? 2 : 1));
        n.note = "F_0 = " + g(in.cohesion_force);
    }
    return n;
}

const char* table = "the seed's table (conclusion; PHYSICS.md §5.3)";

void add_factors(Regime& r, const RegimeInputs& in) {
    auto add = [&](std::string p, std::string m, std::string why) {
        r.factors.push_back({std::move(p), std::move(m), std::move(why)});
    };
    const std::string kappa_soft =
        r.rigid == 0 ? " — but κ ≤ 10³ here: the contact deflection d/κ is not negligible and "
                       "κ is a parameter (the table's κ column holds for κ > 10³)"
                     : "";
    switch (r.flow) {
    case FlowRegime::quasi_static:
        add("preparation", "yes", "until the critical state (ε ~ 1): " + std::string(table));
        add("I", "no",
            "below 10⁻³ (critical state: 10⁻⁴?): " + std::string(table) +
                "; seed §3.3: only μ matters at ε ~ 10⁻² for κ > 1700, I ≤ 10⁻³");
        add("κ", r.rigid == 0 ? "yes" : "at ε ~ 10⁻⁵ only",
            "κ matters at very small strains (ε ~ 10⁻⁵), not at ε ≥ 10⁻²: " + std::string(table) +
                kappa_soft);
        add("e_N or ζ", "no", "for I < 10⁻³: " + std::string(table));
        add("μ", "yes", "everywhere: " + std::string(table));
        add("η", "yes?", "the table's 'O ?': " + std::string(table));
        break;
    case FlowRegime::dense:
        add("preparation", "no",
            "steady flow forgets it: " + std::string(table) +
                "; seed §4.2.1: the steady state is independent of it");
        add("I", "yes",
            "it sets Φ(I) = Φ_m − b I and μ*(I) = μ_s* + a I: seed §4.2.1 "
            "(PHYSICS.md §5.2)");
        add("κ", r.rigid == 0 ? "yes" : "no", std::string(table) + kappa_soft);
        add("e_N or ζ", "no", std::string(table));
        add("μ", "yes", std::string(table));
        add("η", "yes", "steady flows for η < 12, none above: seed §4.2.2 (PHYSICS.md §5.2)");
        break;
    case FlowRegime::collisional:
        add("preparation", "no", std::string(table));
        add("I", "yes", std::string(table));
        add("κ", r.rigid == 0 ? "yes" : "no?",
            "the table's 'N ?': " + std::string(table) + kappa_soft);
        add("e_N or ζ", "yes", "restitution matters only here: " + std::string(table));
        add("μ", "yes", std::string(table));
        add("η", "?", "the table's '?': " + std::string(table));
        break;
    case FlowRegime::unknown:
        add("μ", "yes", "in every regime: " + std::string(table));
        add("others", "?", "I is not known, so the table's row is not: " + in.shear_source);
        break;
    }
}

void add_methods(Regime& r, const RegimeInputs& in) {
    const std::string kappa = r.stiffness_number.known() ? g(r.stiffness_number.value) : "?";
    // ed (seed §2.2.2): binary instantaneous collisions; no lasting contacts.
    MethodAdvice ed{"ed", "", ""};
    switch (r.flow) {
    case FlowRegime::collisional:
        ed.verdict = "suited";
        ed.why = "binary collisions of rigid grains, exact between them; 'works well for strongly "
                 "agitated media' (seed §2.2.2)";
        break;
    case FlowRegime::quasi_static:
    case FlowRegime::dense:
        ed.verdict = "not suited";
        ed.why = "it cannot hold lasting contacts: clusters of more than two grains in contact "
                 "near equilibrium and in dense flows (seed §2.2.2; inelastic collapse)";
        break;
    case FlowRegime::unknown:
        ed.verdict = "depends on I";
        ed.why = "only while no grain rests on another (no lasting contacts, seed §2.2.2)";
        break;
    }
    if (in.cohesion > 0.0 || in.cohesion_force > 0.0) {
        ed.why += "; it has no cohesion";
    }
    // cd (seed §2.2.3): rigid grains, lasting contacts and multiple collisions alike.
    MethodAdvice cd{"cd", "", ""};
    const std::string step = "; the time step is a hidden parameter (it decides how finely a "
                             "sequence of collisions is resolved, seed §2.2.3): check Δt/2";
    if (r.rigid == 0) {
        cd.verdict = "not suited";
        cd.why = "rigid grains: it drops the stiffness, which matters at κ = " + kappa +
                 " ≤ 10³ (" + table + ")";
    } else if (r.flow == FlowRegime::collisional) {
        cd.verdict = "possible";
        cd.why = "it treats agitated states as well as dense ones (seed §2.2.3)" + step;
    } else {
        cd.verdict = r.rigid == 1 ? "suited" : "suited if rigid";
        cd.why = "rigid grains, lasting contacts and multiple collisions in one step, large steps "
                 "(seed §2.2.3)" +
                 step;
    }
    if (in.cohesion > 0.0) {
        cd.why += "; its cohesion is F_0 within D_0 (seed §2.2.3), not the 2D γ model";
    }
    // md (seed §2.2.1): deformable contacts.
    MethodAdvice md{"md", "", ""};
    if (in.law == StiffnessLaw::none) {
        md.verdict = "cannot run";
        md.why = "no stiffness given (md needs kn or E)";
    } else if (r.rigid == 0) {
        md.verdict = "suited";
        md.why = "the stiffness matters here (κ = " + kappa +
                 " ≤ 10³): md is the method with "
                 "contact deflections (seed §2.2.1)";
    } else {
        md.verdict = r.flow == FlowRegime::collisional ? "possible" : "suited";
        md.why = "valid in the rigid limit too (the seed's dense flows: md at κ ≈ 10⁴, §4.1), at "
                 "a step τ_c/50 that shrinks as κ^(−1/2); needed where κ matters (strains ~10⁻⁵)";
    }
    if (in.cohesion > 0.0) {
        md.why += "; md alone has the 2D cohesion model";
    }
    r.methods = {md, cd, ed};
}

} // namespace

FlowRegime flow_regime(double i) {
    if (!std::isfinite(i)) {
        return FlowRegime::unknown;
    }
    if (i < quasi_static_inertial_number) {
        return FlowRegime::quasi_static;
    }
    return i <= collisional_inertial_number ? FlowRegime::dense : FlowRegime::collisional;
}

ShearRegime shear_regime(double i) {
    if (!std::isfinite(i)) {
        return ShearRegime::unknown;
    }
    if (i < shear_quasi_static_inertial_number) {
        return ShearRegime::quasi_static;
    }
    return i <= shear_collisional_inertial_number ? ShearRegime::intermediate
                                                  : ShearRegime::collisional;
}

Regime classify_regime(const RegimeInputs& in) {
    Regime r;
    r.inertial_number = inertial(in);
    r.stiffness_number = stiffness(in);
    r.cohesion_number = cohesion(in);
    r.cohesion_force_number = cohesion_force(in);
    r.restitution = in.restitution;
    r.friction = in.friction;
    const double i = r.inertial_number.value;
    r.flow = flow_regime(i);
    r.shear = shear_regime(i);
    switch (r.flow) {
    case FlowRegime::quasi_static:
        r.flow_text = "quasi-static (I < 10⁻³: the table's rows of solid deformation)";
        break;
    case FlowRegime::dense:
        r.flow_text = "dense flow (10⁻³ ≤ I ≤ 0.1)";
        break;
    case FlowRegime::collisional:
        r.flow_text = "collisional (I > 0.1)";
        break;
    case FlowRegime::unknown:
        r.flow_text = "not known: I is not defined by the scene";
        break;
    }
    switch (r.shear) {
    case ShearRegime::quasi_static:
        r.shear_text = "quasi-static (I < 0.01): lasting contacts, Φ ≈ Φ_m, μ* ≈ μ_s*";
        break;
    case ShearRegime::intermediate:
        r.shear_text = "intermediate (0.01 ≤ I ≤ 0.2): dilation, fewer contacts, more collisions";
        break;
    case ShearRegime::collisional:
        r.shear_text = "collisional (I > 0.2)";
        break;
    case ShearRegime::unknown:
        r.shear_text = "not known";
        break;
    }
    const double kappa = r.stiffness_number.value;
    if (in.law == StiffnessLaw::none || (std::isfinite(kappa) && kappa > rigid_stiffness_number) ||
        kappa == std::numeric_limits<double>::infinity()) {
        r.rigid = 1;
        r.rigidity_text = in.law == StiffnessLaw::none
                              ? "rigid: no stiffness given"
                              : "rigid limit (κ > 10³: κ matters only at strains ~10⁻⁵; the "
                                "seed's dense flows use κ ≈ 10⁴)";
    } else if (std::isfinite(kappa)) {
        r.rigid = 0;
        r.rigidity_text = "deformable (κ ≤ 10³: contact deflections ~ d/κ ≥ 10⁻³ d)";
    } else {
        r.rigidity_text = "not known: κ needs a pressure";
    }
    add_factors(r, in);
    add_methods(r, in);
    return r;
}

template <int D>
RegimeInputs regime_inputs(const Scene<D>& scene) {
    RegimeInputs in;
    in.dimension = D;
    const LawParameters& law = scene.law;
    in.law = law.normal == NormalLaw::hertz ? StiffnessLaw::hertz
             : law.has_kn()                 ? StiffnessLaw::linear
                                            : StiffnessLaw::none;
    in.kn = law.kn;
    in.youngs_modulus = law.youngs_modulus;
    in.restitution = law.restitution;
    in.friction = law.friction;
    in.cohesion = law.cohesion;
    in.cohesion_force = law.cohesion_force;

    // Means over the free grains (the boundary's glued or fixed grains do not flow).
    double mass = 0.0, diameter = 0.0;
    std::size_t free = 0;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        if (!scene.boundary_grain(i)) {
            mass += scene.grains.mass[i];
            diameter += scene.grains.diameter[i];
            ++free;
        }
    }
    if (free > 0) {
        in.mean_mass = mass / static_cast<double>(free);
        in.mean_diameter = diameter / static_cast<double>(free);
    }

    // The gradient axis: the one axis of a box that is not periodic (plane shear, inclines);
    // without a box, the axis gravity acts along, if it is one.
    int gradient = -1;
    if (scene.box.defined) {
        for (int a = 0; a < D; ++a) {
            if (!scene.box.periodic[a]) {
                gradient = gradient == -1 ? a : -2;
            }
        }
    } else {
        for (int a = 0; a < D; ++a) {
            if (scene.gravity[a] != 0.0) {
                gradient = gradient == -1 ? a : -2;
            }
        }
    }
    // The area across the gradient axis (2D: a length): the product over the other axes of the
    // periodic length, or of the distance between two walls facing each other across the axis.
    double area = 1.0;
    for (int b = 0; b < D && gradient >= 0; ++b) {
        if (b == gradient) {
            continue;
        }
        if (scene.box.defined && scene.box.periodic[b]) {
            area *= scene.box.upper[b] - scene.box.lower[b];
            continue;
        }
        double low = std::numeric_limits<double>::infinity(), high = -low;
        for (const Wall<D>& wall : scene.walls) {
            if (wall.normal[b] > 1.0 - 1e-12) {
                low = std::min(low, wall.point[b]);
            } else if (wall.normal[b] < -1.0 + 1e-12) {
                high = std::max(high, wall.point[b]);
            }
        }
        area *= high > low ? high - low : RegimeInputs::unknown;
    }
    if (!std::isfinite(area)) {
        gradient = -3; // an axis without walls facing each other: no area
    }
    const std::string axis_name(1, "xyz"[std::max(gradient, 0)]);

    // Pressure: a stress target, a load-controlled wall, a force-driven body, the weight.
    if (scene.cell.defined && scene.cell.any_stress_axis()) {
        double sum = 0.0;
        int axes = 0;
        for (int a = 0; a < D; ++a) {
            if (scene.cell.control[a] == CellControl::stress) {
                sum += scene.cell.stress[a];
                ++axes;
            }
        }
        in.pressure = sum / axes;
        in.pressure_source = "[cell] stress, the mean of the stress axes' targets";
    }
    for (std::size_t w = 0; w < scene.walls.size() && !std::isfinite(in.pressure); ++w) {
        if (scene.walls[w].load_controlled()) {
            in.pressure = scene.walls[w].pressure;
            in.pressure_source = "wall " + std::to_string(w) + " pressure";
        }
    }
    for (std::size_t b = 0; b < scene.bodies.size() && !std::isfinite(in.pressure); ++b) {
        const Body<D>& body = scene.bodies[b];
        if (gradient >= 0 && body.control[gradient] == AxisControl::force &&
            body.force[gradient] != 0.0) {
            in.pressure = std::abs(body.force[gradient]) / area;
            in.pressure_source = "body " + std::to_string(b) + " force " + g(body.force[gradient]) +
                                 " along " + axis_name + " over " +
                                 (D == 2 ? "the length " : "the area ") + g(area);
        }
    }
    if (!std::isfinite(in.pressure) && gradient >= 0 && scene.gravity[gradient] != 0.0 &&
        free > 0) {
        in.pressure = mass * std::abs(scene.gravity[gradient]) / (2.0 * area);
        in.pressure_source = "gravity: half the weight of the free grains over the " +
                             std::string(D == 2 ? "length " : "area ") + g(area) + " across " +
                             axis_name + " (the mean over the depth)";
        if (!scene.box.defined) {
            in.pressure_source += "; the width between the walls facing each other";
        }
    }
    if (!std::isfinite(in.pressure)) {
        in.pressure_source =
            "no pressure imposed (no [cell] stress axis, load-controlled wall or "
            "force-driven body" +
            std::string(gradient >= 0    ? ""
                        : gradient == -3 ? ", and no width across gravity: walls facing each "
                                           "other or a periodic length"
                                         : ", nor gravity across one non-periodic axis") +
            ")";
        if (gradient >= 0 && scene.gravity[gradient] == 0.0) {
            in.pressure_source += ", no gravity across " + axis_name;
        }
    }

    // Shear rate: Lees–Edwards, two boundaries sliding past each other, a strain rate.
    if (scene.cell.defined && scene.cell.shear_rate != 0.0) {
        in.shear_rate = std::abs(scene.cell.shear_rate);
        in.shear_source = "[cell] shear_rate";
        return in;
    }
    struct Side {
        std::string name;
        double position;
        Vec<D> velocity; // tangential to the gradient axis
    };
    std::vector<Side> sides;
    if (gradient >= 0) {
        for (std::size_t w = 0; w < scene.walls.size(); ++w) {
            const Wall<D>& wall = scene.walls[w];
            if (std::abs(std::abs(wall.normal[gradient]) - 1.0) < 1e-12) {
                Vec<D> v = wall.velocity;
                v[gradient] = 0.0;
                sides.push_back({"wall " + std::to_string(w), wall.point[gradient], v});
            }
        }
        for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
            const Body<D>& body = scene.bodies[b];
            double centre = 0.0;
            std::size_t count = 0;
            for (std::size_t i = 0; i < scene.grain_count(); ++i) {
                if (!scene.grains.body.empty() &&
                    scene.grains.body[i] == static_cast<std::int32_t>(b)) {
                    centre += scene.initial.position[i][gradient];
                    ++count;
                }
            }
            Vec<D> v = body.velocity.at(scene.duration);
            for (int a = 0; a < D; ++a) {
                if (a == gradient || body.control[a] == AxisControl::force) {
                    v[a] = 0.0;
                }
            }
            if (count > 0) {
                sides.push_back({"body " + std::to_string(b), centre / count, v});
            }
        }
    }
    if (sides.size() >= 2) {
        const auto [low, high] =
            std::minmax_element(sides.begin(), sides.end(), [](const Side& a, const Side& b) {
                return a.position < b.position;
            });
        const double gap = high->position - low->position;
        const double dv = (high->velocity - low->velocity).norm();
        if (gap > 0.0 && dv > 0.0) {
            in.shear_rate = dv / gap;
            in.shear_source =
                low->name + " and " + high->name + ": |ΔV| = " + g(dv) + " over the gap " + g(gap);
            return in;
        }
    }
    if (scene.cell.defined) {
        double rate = 0.0;
        for (int a = 0; a < D; ++a) {
            if (scene.cell.control[a] == CellControl::strain_rate) {
                rate = std::max(rate, std::abs(scene.cell.strain_rate[a]));
            }
        }
        if (rate > 0.0) {
            in.shear_rate = rate;
            in.shear_source = "[cell] strain rate ε̇ (the largest |ε̇|; I with ε̇, seed §2.3.4)";
            return in;
        }
    }
    in.shear_source = sides.size() >= 2
                          ? "no shear imposed: the boundaries facing each other across " +
                                axis_name + " do not slide past each other"
                          : "no shear imposed (no [cell] shear_rate or strain rate, no two "
                            "boundaries sliding past each other across the non-periodic axis)";
    return in;
}

void print_regime(const Regime& r, std::ostream& out) {
    const auto row = [&](const std::string& name, const std::string& value) {
        report_text::row(out, name, value, 24);
    };
    out << "regime (the seed's table: docs/theory/regimes.md)\n";
    for (const RegimeNumber* n :
         {&r.inertial_number, &r.stiffness_number, &r.cohesion_number, &r.cohesion_force_number}) {
        if (n == &r.cohesion_force_number && !n->known() &&
            n->note.find("F_0 = 0") != n->note.npos) {
            continue;
        }
        const std::string value = n->known() || std::isinf(n->value)
                                      ? g(n->value) + "   (" + n->formula + "; " + n->note + ")"
                                      : "not computed: " + n->note;
        row(n->name, value);
    }
    row("e_N", g(r.restitution));
    row("μ", g(r.friction));
    row("flow (seed's table)", r.flow_text);
    row("plane shear (§4.2.1)", r.shear_text);
    row("stiffness", r.rigidity_text);
    out << "  what matters there\n";
    for (const RegimeFactor& f : r.factors) {
        row("  " + f.parameter, f.matters + ": " + f.why);
    }
    out << "  methods\n";
    for (const MethodAdvice& m : r.methods) {
        row("  " + m.method, m.verdict + ": " + m.why);
    }
}

template RegimeInputs regime_inputs<2>(const Scene<2>&);
template RegimeInputs regime_inputs<3>(const Scene<3>&);

} // namespace grains
