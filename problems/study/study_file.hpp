#pragma once
// A study: one scene run over a list of points (each a set of scene-key overrides) by one or
// more methods, its runs measured in their steady state and the seed's laws fitted to the
// measurements (docs/study.md). This file reads the study's TOML description:
//
//     scene = "shear.toml"            # relative to the study file
//     methods = ["md", "cd"]
//     chain = true                    # point k starts from point k−1's last frame (scene key
//                                     # `from`), per method, in the order of the points
//     series = ["solid_fraction", "effective_friction", "inertial_number"]
//     [method.cd]
//     set = ["law.restitution=0"]     # overrides for this method only
//     [[point]]
//     name = "I=0.1"
//     set = ["cell.shear_rate=0.1"]
//     values = { shear_rate = 0.1 }   # numbers a fit may use as its x or y
//     [[fit]]
//     law = "linear"                  # y = p0 + p1 x
//     x = "inertial_number"           # a measured series, or "values.NAME", either of them
//     y = "effective_friction"        # divided by a point's value: "momentum_x / values.M"
//     parameters = ["mu_s", "a"]
//     reference = [0.25, 1.0]         # published values, drawn beside the fit
//     arrest_series = "kinetic_energy / values.Mgd"   # the fit's points are arrest thresholds:
//     arrest_below = 1e-5             # per y, the x between the arrested and the flowing runs
//     hold = { theta_M = 35.0 }       # parameters kept at a value, not fitted
//
// Every key is checked as the scene reader checks its own (core/toml_fields.hpp): an unknown key,
// a wrong type or an empty list is a SceneError naming the file, line and key.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace grains {

// The laws a study fits (problems/study/study_fit.hpp gives their equations).
enum class FitLaw {
    linear,       // y = p0 + p1 x
    proportional, // y = p0 x (the flow rule V/√(gH) = β H/H_stop)
    arrest,       // y = p0 (p1 − x)/(x − p2): H_stop(θ) = B (θ_M − θ)/(θ − θ_m)
};

struct StudyFit {
    std::string name;
    FitLaw law = FitLaw::linear;
    std::string x; // a series name or "values.NAME"
    std::string y;
    std::vector<std::string> parameters;     // one name per parameter of the law
    std::vector<double> reference;           // published values, or empty
    std::optional<double> x_min, x_max;      // the points used (inclusive)
    std::vector<double> start;               // starting values of a nonlinear fit
    std::vector<std::optional<double>> held; // per parameter: kept at this value (hold = {...})
    // An arrest fit (docs/study.md, "Arrest thresholds"): a run is arrested when the last
    // sample of `arrest_series` is below `arrest_below`; x and y are then values.NAME, and the
    // fit's points are, per value of y, the middle of the bracket in x between the arrested
    // runs and the flowing ones. Empty: the points are the runs themselves.
    std::string arrest_series;
    double arrest_below = 0.0;
};

// A fit axis: a measured series or "values.NAME", optionally divided by a point's value,
// "SERIES / values.NAME" (the flow rule's V/√(gH) from Σ m v_x over M √(gH)).
struct StudyAxis {
    std::string quantity; // a series name or "values.NAME"
    std::string divisor;  // the NAME of values.NAME, or empty
};
StudyAxis parse_study_axis(const std::string& axis);

struct StudyPoint {
    std::string name;
    std::vector<std::string> overrides;   // --set KEY=VALUE
    std::map<std::string, double> values; // named numbers of the point
};

struct Study {
    std::filesystem::path path;  // the study file
    std::filesystem::path scene; // resolved against the study file's directory
    std::string description;
    std::vector<std::string> methods;
    std::map<std::string, std::vector<std::string>> method_overrides;
    std::vector<std::string> overrides; // for every point and method
    bool chain = false;
    std::vector<std::string> series;   // measured in every run
    std::optional<double> steady_from; // time; default: the series' common MSER-5 start
    std::vector<StudyPoint> points;
    std::vector<StudyFit> fits;
    std::string source_text;
};

// The series a study measures when it does not say: the seed's quantities.
std::vector<std::string> default_study_series();

Study read_study(const std::filesystem::path& path);

// The number of parameters of a law, and its name in the study file.
std::size_t fit_parameter_count(FitLaw law);
std::string fit_law_name(FitLaw law);

} // namespace grains
