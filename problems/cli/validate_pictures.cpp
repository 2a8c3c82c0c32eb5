#include "problems/cli/validate_pictures.hpp"

#include "core/errors.hpp"
#include "core/run_reader.hpp"
#include "problems/cli/picture_command.hpp"
#include "problems/compare/compare.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdlib>
#include <map>

namespace grains {

namespace {

// Whether the run's last frame lists a contact (a picture of grains alone says little).
bool last_frame_has_contacts(const RunReader& run) {
    if (run.frame_count() == 0) {
        return false;
    }
    const std::size_t last = run.frame_count() - 1;
    return run.dimension() == 2 ? run.read_contacts<2>(last).size() > 0
                                : run.read_contacts<3>(last).size() > 0;
}

bool has_profiles(const std::filesystem::path& file) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
        return false;
    }
    const bool found = H5Lexists(f, "profiles", H5P_DEFAULT) > 0;
    H5Fclose(f);
    return found;
}

} // namespace

bool can_draw_pictures(const std::string& python) {
    const std::string line = python + " -c 'import h5py, matplotlib' >/dev/null 2>&1";
    return std::system(line.c_str()) == 0;
}

std::vector<std::filesystem::path> runs_written_since(const std::filesystem::path& dir,
                                                      std::filesystem::file_time_type since) {
    std::vector<std::filesystem::path> out;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
        if (entry.path().extension() == ".h5" && entry.last_write_time(error) >= since) {
            out.push_back(entry.path());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

void case_pictures(const std::string& python, const std::string& case_id,
                   const std::vector<std::filesystem::path>& runs,
                   const std::filesystem::path& report_dir, ReportDocument& doc) {
    std::string stem = case_id;
    std::replace(stem.begin(), stem.end(), '/', '-');
    // Each method's last run (in name order) with contacts in its last frame; the runs with
    // profiles.
    std::map<std::string, std::filesystem::path> chains;
    std::vector<std::filesystem::path> profiled;
    for (const std::filesystem::path& file : runs) {
        try {
            const RunReader run(file);
            if (last_frame_has_contacts(run)) {
                chains[run.method()] = file;
            }
        } catch (const std::exception&) {
            continue; // a file the case left unfinished: no picture
        }
        if (has_profiles(file)) {
            profiled.push_back(file);
        }
    }
    for (const auto& [method, file] : chains) {
        PictureCommand picture;
        picture.run = file;
        picture.output = report_dir / (stem + "-" + method + "-forces.png");
        picture.python = python;
        std::string failure;
        try {
            failure = draw_picture(picture, checked_picture_frame(picture));
        } catch (const SceneError& e) {
            failure = e.what();
        }
        if (failure.empty()) {
            doc.image(picture.output, method + ": force chains of the last frame of " +
                                          file.filename().string() + " (width ∝ the normal force)");
        } else {
            doc.paragraph(method + ": no force-chain picture (" + failure + ").");
        }
    }
    if (profiled.empty()) {
        return;
    }
    const std::filesystem::path plots = report_dir / (stem + "-plots");
    std::filesystem::create_directories(plots);
    std::string note;
    if (draw_run_plots(python, plots, profiled, 0, note) &&
        std::filesystem::exists(plots / "profiles.png")) {
        const std::filesystem::path png = report_dir / (stem + "-profiles.png");
        std::filesystem::copy_file(plots / "profiles.png", png,
                                   std::filesystem::copy_options::overwrite_existing);
        doc.image(png, "profiles across the gradient axis, averaged over the second half of the "
                       "runs with profiles");
    } else if (!note.empty()) {
        doc.paragraph(note);
    }
}

} // namespace grains
