// The grains command line: run, check, demo, solve, compare, validate, measure, picture
// (docs/user-guide.md).
//
// Exit codes: 0 success, 1 bad input (scene file, --set, command line; one line on stderr),
// 2 the run failed (divergence, output error; the output file keeps what was written; for
// compare: no method ran to the end; for picture: the picture could not be drawn), 3 validate:
// a validation check failed.
#include "core/errors.hpp"
#include "problems/cli/commands.hpp"
#include "problems/cli/measure_command.hpp"
#include "problems/cli/picture_command.hpp"
#include "problems/cli/solve_command.hpp"
#include "problems/cli/validate_command.hpp"
#include "problems/compare/compare.hpp"
#include "problems/study/study_command.hpp"
#include "solvers/registry.hpp"

#include <CLI/CLI.hpp>
#include <hdf5.h>
#include <omp.h>

#include <iostream>

int main(int argc, char** argv) {
    using namespace grains;
    // Every HDF5 failure reaches the user as one line (RunFileError, FCLib errors), including
    // those of closes during unwinding, outside the calls that silence HDF5 themselves.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    CLI::App app{"grains: discrete simulation of granular materials"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("grains ") + GRAINS_VERSION);
    int threads = 0;
    app.add_option("--threads", threads, "OpenMP threads (default: all cores)")
        ->check(CLI::PositiveNumber);

    std::string methods_help = "method:";
    for (const std::string& name : method_names()) {
        methods_help += "\n  " + name + ": " + method_summary(name);
    }

    RunCommand run;
    CLI::App* run_app = app.add_subcommand("run", "run a scene with one method");
    run_app->add_option("scene", run.scene, "scene file (TOML)")->required();
    run_app->add_option("--method,-m", run.method, methods_help)->required();
    run_app->add_option("--out,-o", run.output, "output file (default <scene>-<method>.h5)");
    run_app->add_option("--set", run.overrides, "override a scene key: --set law.kn=2e5")
        ->take_all();
    run_app->add_flag("--quiet,-q", run.quiet, "no progress line");

    std::filesystem::path check_scene;
    std::vector<std::string> check_overrides;
    CLI::App* check_app =
        app.add_subcommand("check", "validate a scene and print its derived numbers");
    check_app->add_option("scene", check_scene, "scene file (TOML)")->required();
    check_app->add_option("--set", check_overrides, "override a scene key")->take_all();

    DemoCommand demo;
    CLI::App* demo_app = app.add_subcommand(
        "demo", "the built-in two-grain collision with every method, then a plane shear compared");
    demo_app->add_option("--out,-o", demo.directory, "directory for the output files");
    demo_app->add_flag("--quiet,-q", demo.quiet, "no progress line");
    demo_app->add_flag("--no-shear{false}", demo.plane_shear,
                       "the two-grain collision only, without the plane shear");

    SolveCommand solve;
    CLI::App* solve_app = app.add_subcommand(
        "solve", "solve an FCLib frictional contact problem with one of cd's solvers");
    solve_app->add_option("problem", solve.problem, "FCLib file (HDF5)")->required();
    solve_app->add_option("--solver", solve.solver, "nsgs or apgd")
        ->check(CLI::IsMember({"nsgs", "apgd"}));
    solve_app->add_option("--tolerance", solve.tolerance, "on the normalised natural-map residual")
        ->check(CLI::PositiveNumber);
    solve_app->add_option("--max-iterations", solve.max_iterations, "sweeps or iterations")
        ->check(CLI::PositiveNumber);
    solve_app->add_option("--over-relaxation", solve.over_relaxation, "nsgs: ω in (0, 2)")
        ->check(CLI::Range(0.0, 2.0));
    solve_app
        ->add_option("--residual-interval", solve.residual_interval,
                     "iterations between two residual checks (and the last one)")
        ->check(CLI::PositiveNumber);
    solve_app->add_option("--history", solve.history,
                          "write the residual after every iteration to this CSV file");

    CompareCommand compare;
    CLI::App* compare_app = app.add_subcommand(
        "compare", "run one scene with several methods and write a side-by-side report");
    compare_app->add_option("scene", compare.scene, "scene file (TOML)")->required();
    compare_app
        ->add_option("--methods", compare.methods, "comma-separated methods (default md,cd,ed)")
        ->delimiter(',');
    compare_app->add_option("--out,-o", compare.directory,
                            "directory for the runs and report.md/.html (default <scene>-compare)");
    compare_app->add_option("--reference", compare.reference,
                            "method the differences are relative to (default: the first that ran)");
    compare_app->add_option("--grain", compare.grain,
                            "grain whose velocity is plotted (default: the fastest at t = 0)");
    compare_app->add_option("--set", compare.overrides, "override a scene key")->take_all();
    compare_app->add_option("--python", compare.python, "Python with h5py and matplotlib");
    compare_app->add_flag("--no-plots{false}", compare.plots, "tables only, no Python");
    compare_app->add_flag("--quiet,-q", compare.quiet, "no progress line");

    ValidateCommand validate;
    CLI::App* validate_app =
        app.add_subcommand("validate", "run every validation case and write a report");
    validate_app->add_flag("--quick", validate.quick,
                           "the small variants, without the [long] tests (what CI runs)");
    validate_app->add_option("--out,-o", validate.directory,
                             "directory for validation.md/.html and the runs");
    validate_app->add_option("--source", validate.source_dir,
                             "repository holding validation/ (default: the one built from)");
    validate_app->add_option("--tests", validate.tests_program,
                             "the Catch2 test program (default: the build tree's)");
    validate_app->add_option("--only", validate.only, "case or suite ids (cross/incline, md, …)")
        ->delimiter(',');

    MeasureCommand measure;
    CLI::App* measure_app = app.add_subcommand(
        "measure", "statistics of a run file's series: steady state, means and error bars");
    measure_app->add_option("run", measure.run, "run file (HDF5)")->required();
    measure_app->add_option("--from", measure.from,
                            "start of the averages (default: each series' MSER-5 start)");
    measure_app->add_option("--series", measure.series, "comma-separated series (default: all)")
        ->delimiter(',');
    measure_app->add_option("--csv", measure.csv, "also write the table to this CSV file");

    PictureCommand picture;
    CLI::App* picture_app = app.add_subcommand(
        "picture", "force-chain picture of a frame: contacts as segments, width ∝ normal force");
    picture_app->add_option("run", picture.run, "run file (HDF5)")->required();
    picture_app->add_option("--out,-o", picture.output, "FILE.png or FILE.svg")->required();
    picture_app->add_option("--frame", picture.frame,
                            "frame to draw (default −1, the last; negative counts from the end)");
    picture_app->add_option("--colour", picture.colour,
                            "grain colour: speed (default), spin, coordination or none");
    picture_app->add_option("--slab", picture.slab,
                            "3D: AXIS:LOW:HIGH, the grains drawn (default: a central slab two "
                            "mean diameters thick normal to the last axis)");
    picture_app->add_option("--python", picture.python, "Python with h5py and matplotlib");

    StudyCommand study;
    CLI::App* study_app = app.add_subcommand(
        "study", "run a scene over a study's points and methods, measure and fit the laws");
    study_app->add_option("study", study.study, "study file (TOML, docs/study.md)")->required();
    study_app->add_option("--out,-o", study.directory,
                          "directory for the runs and the report (default <study>-study)");
    study_app->add_option("--jobs,-j", study.jobs, "runs at a time (default: one per core)")
        ->check(CLI::PositiveNumber);
    study_app->add_option("--python", study.python, "Python with matplotlib");
    study_app->add_flag("--no-plots{false}", study.plots, "tables only, no Python");
    study_app->add_flag("--quiet,-q", study.quiet, "no line per run");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 1;
    }
    if (threads > 0) {
        omp_set_num_threads(threads);
    }
    try {
        if (*run_app) {
            return run_command(run, std::cout);
        }
        if (*check_app) {
            return check_command(check_scene, check_overrides, std::cout);
        }
        if (*solve_app) {
            return solve_command(solve, std::cout);
        }
        if (*compare_app) {
            return compare_command(compare, std::cout);
        }
        if (*validate_app) {
            return validate_command(validate, std::cout);
        }
        if (*measure_app) {
            return measure_command(measure, std::cout);
        }
        if (*picture_app) {
            return picture_command(picture, std::cout);
        }
        if (*study_app) {
            return study_command(study, std::cout);
        }
        return demo_command(demo, std::cout);
    } catch (const SceneError& e) {
        std::cerr << e.what() << '\n';
        return 1;
    } catch (const std::invalid_argument& e) {
        std::cerr << "grains: " << e.what() << '\n';
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "grains: " << e.what() << '\n';
        return 2;
    }
}
