#include "problems/study/study_runs.hpp"

#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

extern char** environ;

namespace grains {

namespace {

std::string joined(const std::vector<std::string>& lines) {
    std::string s;
    for (const std::string& line : lines) {
        s += (s.empty() ? "" : "\n") + line;
    }
    return s;
}

// The wall time a finished run took, kept beside its file.
std::filesystem::path seconds_file(const StudyRun& run) {
    std::filesystem::path p = run.file;
    p.replace_extension(".seconds");
    return p;
}

bool already_done(StudyRun& run) {
    if (!std::filesystem::exists(run.file)) {
        return false;
    }
    try {
        const RunReader reader(run.file);
        if (reader.status() != "completed" || reader.overrides() != joined(run.overrides)) {
            return false;
        }
    } catch (const std::exception&) {
        return false;
    }
    std::ifstream in(seconds_file(run));
    if (!(in >> run.seconds)) {
        run.seconds = -1.0;
    }
    return true;
}

struct Running {
    std::size_t run;
    std::chrono::steady_clock::time_point start;
};

pid_t spawn(const StudyRun& run, const StudyRunOptions& options,
            const std::filesystem::path& scene) {
    std::vector<std::string> args{options.program.string(),
                                  "--threads",
                                  std::to_string(options.threads_per_run),
                                  "run",
                                  scene.string(),
                                  "--method",
                                  run.method,
                                  "--out",
                                  run.file.string(),
                                  "--quiet"};
    if (!run.overrides.empty()) {
        args.emplace_back("--set");
        args.insert(args.end(), run.overrides.begin(), run.overrides.end());
    }
    std::vector<char*> argv;
    for (std::string& a : args) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, run.log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    pid_t pid = -1;
    const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return error == 0 ? pid : -1;
}

std::string last_line(const std::filesystem::path& log) {
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line)) {
        if (!line.empty()) {
            last = line;
        }
    }
    return last;
}

} // namespace

std::vector<StudyRun> plan_study_runs(const Study& study, const std::filesystem::path& directory) {
    std::vector<StudyRun> runs;
    const std::filesystem::path dir = std::filesystem::absolute(directory) / "runs";
    for (const std::string& method : study.methods) {
        std::optional<std::size_t> previous;
        double end = 0.0;
        for (std::size_t k = 0; k < study.points.size(); ++k) {
            StudyRun run;
            run.point = k;
            run.method = method;
            run.name = study.points[k].name + "-" + method;
            run.file = dir / (run.name + ".h5");
            run.log = dir / (run.name + ".log");
            run.overrides = study.overrides;
            if (const auto it = study.method_overrides.find(method);
                it != study.method_overrides.end()) {
                run.overrides.insert(run.overrides.end(), it->second.begin(), it->second.end());
            }
            run.overrides.insert(run.overrides.end(), study.points[k].overrides.begin(),
                                 study.points[k].overrides.end());
            if (study.chain) {
                // Each point runs for its scene's duration after the end of the one it starts
                // from: the continued run's `duration` is its end time (docs/scene-file.md,
                // continuing a run).
                const AnyScene scene = read_scene_file(study.scene, run.overrides);
                end += std::visit([](const auto& s) { return s.duration; }, scene);
                if (previous) {
                    run.after = previous;
                    run.overrides.push_back("from=\"" + runs[*previous].file.string() + "\"");
                }
                std::ostringstream duration;
                duration.precision(17);
                duration << "duration=" << end;
                run.overrides.push_back(duration.str());
            }
            previous = runs.size();
            runs.push_back(std::move(run));
        }
    }
    return runs;
}

void execute_study_runs(std::vector<StudyRun>& runs, const StudyRunOptions& options,
                        std::ostream& out, const std::filesystem::path& scene) {
    for (StudyRun& run : runs) {
        std::filesystem::create_directories(run.file.parent_path());
        if (already_done(run)) {
            run.outcome = StudyRun::Outcome::reused;
        }
    }
    std::map<pid_t, Running> running;
    const auto stopped = [&] {
        return options.stop != nullptr && options.stop->load(std::memory_order_relaxed) != 0;
    };
    bool told = false;
    while (true) {
        if (stopped() && !told) {
            // The children share the terminal's process group and get a terminal's SIGINT too;
            // a SIGTERM sent to the study alone must reach them as well.
            for (const auto& [pid, r] : running) {
                kill(pid, SIGTERM);
            }
            told = true;
        }
        // Runs whose predecessor failed or was skipped are skipped; ready runs start.
        for (std::size_t k = 0; k < runs.size(); ++k) {
            StudyRun& run = runs[k];
            if (run.outcome != StudyRun::Outcome::pending) {
                continue;
            }
            const bool waiting = std::any_of(running.begin(), running.end(),
                                             [&](const auto& e) { return e.second.run == k; });
            if (waiting) {
                continue;
            }
            if (run.after) {
                const StudyRun& before = runs[*run.after];
                if (before.outcome == StudyRun::Outcome::failed ||
                    before.outcome == StudyRun::Outcome::skipped) {
                    run.outcome = StudyRun::Outcome::skipped;
                    run.note = "not run: it starts from " + before.name + ", which did not finish";
                    continue;
                }
                if (before.outcome != StudyRun::Outcome::reused &&
                    before.outcome != StudyRun::Outcome::completed) {
                    continue;
                }
            }
            if (stopped() || static_cast<int>(running.size()) >= options.jobs) {
                continue;
            }
            const pid_t pid = spawn(run, options, scene);
            if (pid < 0) {
                run.outcome = StudyRun::Outcome::failed;
                run.note = "could not start " + options.program.string();
                continue;
            }
            running[pid] = {k, std::chrono::steady_clock::now()};
            if (!options.quiet) {
                out << "study: started " << run.name << '\n' << std::flush;
            }
        }
        if (running.empty()) {
            break;
        }
        int status = 0;
        const pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid <= 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            continue;
        }
        const auto it = running.find(pid);
        if (it == running.end()) {
            continue;
        }
        StudyRun& run = runs[it->second.run];
        run.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.start)
                .count();
        running.erase(it);
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        if (code == 0) {
            run.outcome = StudyRun::Outcome::completed;
            std::ofstream(seconds_file(run)) << run.seconds << '\n';
        } else if (stopped()) {
            run.outcome = StudyRun::Outcome::pending;
            run.note = "interrupted";
        } else {
            run.outcome = StudyRun::Outcome::failed;
            run.note = "exit " + std::to_string(code) + ": " + last_line(run.log);
        }
        if (!options.quiet) {
            out << "study: " << run.name << ' '
                << (code == 0 ? "done" : "ended (" + std::to_string(code) + ")") << " in "
                << run.seconds << " s\n"
                << std::flush;
        }
    }
}

} // namespace grains
