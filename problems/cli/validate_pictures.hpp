#pragma once
// The pictures of `grains validate`'s report (problems/cli/validate_command.hpp): for the run
// files a validation case wrote, the force-chain picture of the last frame
// (problems/cli/picture_command.hpp) of each method's last run whose last frame has contacts,
// and the profile plots (problems/compare/plot_runs.py, as `grains compare` draws them) of the
// runs that have /profiles, written beside the report and embedded in it. Without a Python that
// imports h5py and matplotlib, one note in the report and no picture.
#include "problems/report/report_document.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace grains {

// Whether `python` imports h5py and matplotlib (one process, checked once per report).
bool can_draw_pictures(const std::string& python);

// The run files (*.h5) directly under `dir` last written at or after `since`, in name order.
std::vector<std::filesystem::path> runs_written_since(const std::filesystem::path& dir,
                                                      std::filesystem::file_time_type since);

// Draws and embeds the pictures of one case's runs into `report_dir` (names prefixed by the
// case's id, '/' replaced by '-'); a picture that cannot be drawn leaves a one-line note.
void case_pictures(const std::string& python, const std::string& case_id,
                   const std::vector<std::filesystem::path>& runs,
                   const std::filesystem::path& report_dir, ReportDocument& doc);

} // namespace grains
