#include "problems/study/study_file.hpp"

#include "core/errors.hpp"
#include "core/scene_limits.hpp"
#include "core/toml_fields.hpp"
#include "solvers/registry.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace grains {

namespace {

// A point or run name becomes a file name: letters, digits and `._-=+` only.
void check_name(TomlFields& f, const std::string& name) {
    if (name.empty() || name.size() > 64) {
        f.fail("name", "must have 1 to 64 characters");
    }
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-' || c == '=' ||
                        c == '+';
        if (!ok) {
            f.fail("name", "may hold only letters, digits and . _ - = + (it names the run files)");
        }
    }
}

void check_overrides(TomlFields& f, const std::vector<std::string>& overrides) {
    for (const std::string& o : overrides) {
        if (o.find('=') == std::string::npos || o.front() == '=') {
            f.fail("set", "\"" + o + "\" is not KEY=VALUE");
        }
    }
}

// An inline table of named finite numbers, `key = { a = 1.0, b = 2.0 }` (empty when absent).
std::map<std::string, double> number_table(TomlFields& f, std::string_view key,
                                           const std::string& example) {
    std::map<std::string, double> numbers;
    const toml::node* node = f.raw(key);
    if (node == nullptr) {
        return numbers;
    }
    const toml::table* table = node->as_table();
    if (table == nullptr) {
        f.fail(key, "expected a table of numbers: " + example);
    }
    for (const auto& [name, value] : *table) {
        const std::optional<double> x = value.value<double>();
        if (!x || !std::isfinite(*x)) {
            f.fail(key, "\"" + std::string(name.str()) + "\" must be a finite number");
        }
        numbers[std::string(name.str())] = *x;
    }
    return numbers;
}

StudyPoint read_point(TomlFields& f, std::size_t index) {
    StudyPoint p;
    p.name = f.string("name", "point" + std::to_string(index + 1));
    check_name(f, p.name);
    p.overrides = f.strings("set", std::vector<std::string>{});
    check_overrides(f, p.overrides);
    p.values = number_table(f, "values", "values = { name = 1.0 }");
    f.finish();
    return p;
}

StudyFit read_fit(TomlFields& f) {
    StudyFit fit;
    const std::string law = f.choice("law", {"linear", "proportional", "arrest"});
    fit.law = law == "linear" ? FitLaw::linear
                              : (law == "proportional" ? FitLaw::proportional : FitLaw::arrest);
    fit.x = f.string("x");
    fit.y = f.string("y");
    fit.name = f.string("name", fit.y + "(" + fit.x + ")");
    const std::size_t count = fit_parameter_count(fit.law);
    std::vector<std::string> names;
    for (std::size_t k = 0; k < count; ++k) {
        names.push_back("p" + std::to_string(k));
    }
    fit.parameters = f.strings("parameters", names);
    if (fit.parameters.size() != count) {
        f.fail("parameters", "the " + law + " law has " + std::to_string(count) + " parameters, " +
                                 std::to_string(fit.parameters.size()) + " names given");
    }
    fit.reference = f.number_list("reference", std::vector<double>{});
    if (!fit.reference.empty() && fit.reference.size() != count) {
        f.fail("reference", "the " + law + " law has " + std::to_string(count) + " parameters");
    }
    fit.start = f.number_list("start", std::vector<double>{});
    if (!fit.start.empty() && fit.start.size() != count) {
        f.fail("start", "the " + law + " law has " + std::to_string(count) + " parameters");
    }
    if (f.has("x_min")) {
        fit.x_min = f.number("x_min", Range::any());
    }
    if (f.has("x_max")) {
        fit.x_max = f.number("x_max", Range::any());
    }
    fit.held.assign(count, std::nullopt);
    for (const auto& [name, value] : number_table(f, "hold", "hold = { theta_M = 35.0 }")) {
        const auto it = std::find(fit.parameters.begin(), fit.parameters.end(), name);
        if (it == fit.parameters.end()) {
            f.fail("hold", "\"" + name + "\" is not one of the fit's parameters");
        }
        fit.held[static_cast<std::size_t>(it - fit.parameters.begin())] = value;
    }
    fit.arrest_series = f.string("arrest_series", "");
    if (!fit.arrest_series.empty()) {
        fit.arrest_below = f.number("arrest_below", Range::any());
        if (fit.x.rfind("values.", 0) != 0 || fit.y.rfind("values.", 0) != 0) {
            f.fail("arrest_series", "an arrest fit's x and y are values.NAME of the points (the "
                                    "angle varied and the thickness held), not series");
        }
    } else if (f.has("arrest_below")) {
        f.fail("arrest_below", "needs arrest_series");
    }
    f.finish();
    return fit;
}

// An axis names series the study measures and values every point has.
void check_axis(TomlFields& f, const Study& study, std::string_view key, const std::string& axis) {
    const std::size_t slash = axis.find('/');
    if (slash != std::string::npos && parse_study_axis(axis).divisor.empty()) {
        f.fail(key, "\"" + axis + "\": the divisor of SERIES / values.NAME must be values.NAME");
    }
    const StudyAxis a = parse_study_axis(axis);
    const auto check_value = [&](const std::string& name) {
        for (const StudyPoint& p : study.points) {
            if (!p.values.contains(name)) {
                f.fail(key, "point \"" + p.name + "\" has no value \"" + name + "\"");
            }
        }
    };
    if (a.quantity.rfind("values.", 0) == 0) {
        check_value(a.quantity.substr(7));
    } else if (std::find(study.series.begin(), study.series.end(), a.quantity) ==
               study.series.end()) {
        f.fail(key, "\"" + a.quantity +
                        "\" is neither a measured series (list it in `series`) nor values.NAME");
    }
    if (!a.divisor.empty()) {
        check_value(a.divisor);
    }
}

} // namespace

StudyAxis parse_study_axis(const std::string& axis) {
    const auto trim = [](std::string t) {
        const auto b = t.find_first_not_of(' ');
        const auto e = t.find_last_not_of(' ');
        return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
    };
    const std::size_t slash = axis.find('/');
    if (slash == std::string::npos) {
        return {trim(axis), ""};
    }
    const std::string divisor = trim(axis.substr(slash + 1));
    if (divisor.rfind("values.", 0) != 0 || divisor.size() == 7) {
        return {trim(axis.substr(0, slash)), ""}; // refused by the study file's check
    }
    return {trim(axis.substr(0, slash)), divisor.substr(7)};
}

std::vector<std::string> default_study_series() {
    return {"solid_fraction",   "effective_friction", "inertial_number",
            "pressure",         "shear_stress",       "coordination",
            "rattler_fraction", "mobilisation",       "velocity_fluctuation"};
}

std::size_t fit_parameter_count(FitLaw law) {
    switch (law) {
    case FitLaw::linear:
        return 2;
    case FitLaw::proportional:
        return 1;
    case FitLaw::arrest:
        return 3;
    }
    return 0;
}

std::string fit_law_name(FitLaw law) {
    switch (law) {
    case FitLaw::linear:
        return "linear";
    case FitLaw::proportional:
        return "proportional";
    case FitLaw::arrest:
        return "arrest";
    }
    return {};
}

Study read_study(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw SceneError(path.string() + ": cannot open the study file");
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    Study study;
    study.path = path;
    study.source_text = buffer.str();
    const std::string& text = study.source_text;
    check_nesting(text, path.string());
    toml::table doc;
    try {
        doc = toml::parse(text, path.string());
    } catch (const toml::parse_error& e) {
        throw SceneError(where(e.source(), path.string()) +
                         "malformed TOML: " + std::string(e.description()));
    }
    TomlFields top(doc, "", path.string(), text);
    study.scene = path.parent_path() / top.string("scene");
    if (!std::filesystem::exists(study.scene)) {
        top.fail("scene", "no such file: " + study.scene.string());
    }
    study.description = top.string("description", "");
    study.methods = top.strings("methods", std::vector<std::string>{"md"});
    const std::vector<std::string> known = method_names();
    std::set<std::string> seen;
    for (const std::string& m : study.methods) {
        if (std::find(known.begin(), known.end(), m) == known.end()) {
            top.fail("methods", "unknown method \"" + m + "\"");
        }
        if (!seen.insert(m).second) {
            top.fail("methods", "\"" + m + "\" is listed twice");
        }
    }
    study.overrides = top.strings("set", std::vector<std::string>{});
    check_overrides(top, study.overrides);
    study.chain = top.boolean("chain", false);
    study.series = top.strings("series", default_study_series());
    if (top.has("steady_from")) {
        study.steady_from = top.number("steady_from", Range::non_negative());
    }
    if (const toml::node* node = top.raw("method")) {
        const toml::table* table = node->as_table();
        if (table == nullptr) {
            top.fail("method", "expected a table [method.NAME]");
        }
        for (const auto& [key, value] : *table) {
            const std::string name(key.str());
            if (std::find(study.methods.begin(), study.methods.end(), name) ==
                study.methods.end()) {
                top.fail("method", "[method." + name + "]: \"" + name +
                                       "\" is not among the study's methods");
            }
            if (!value.is_table()) {
                top.fail("method", "[method." + name + "] must be a table");
            }
            TomlFields f(*value.as_table(), "[method." + name + "]", path.string(), text);
            study.method_overrides[name] = f.strings("set", std::vector<std::string>{});
            check_overrides(f, study.method_overrides[name]);
            f.finish();
        }
    }
    const toml::array* points = top.table_array("point");
    if (points == nullptr) {
        top.fail_table("a study needs at least one [[point]]");
    }
    std::set<std::string> point_names;
    for (std::size_t k = 0; k < points->size(); ++k) {
        TomlFields f(*points->get(k)->as_table(), "[[point]] " + std::to_string(k + 1),
                     path.string(), text);
        StudyPoint p = read_point(f, k);
        if (!point_names.insert(p.name).second) {
            f.fail("name", "\"" + p.name + "\" names two points");
        }
        study.points.push_back(std::move(p));
    }
    if (const toml::array* fits = top.table_array("fit")) {
        for (std::size_t k = 0; k < fits->size(); ++k) {
            TomlFields f(*fits->get(k)->as_table(), "[[fit]] " + std::to_string(k + 1),
                         path.string(), text);
            StudyFit fit = read_fit(f);
            check_axis(f, study, "x", fit.x);
            check_axis(f, study, "y", fit.y);
            if (!fit.arrest_series.empty()) {
                check_axis(f, study, "arrest_series", fit.arrest_series);
            }
            study.fits.push_back(std::move(fit));
        }
    }
    top.finish();
    return study;
}

} // namespace grains
