#pragma once
// RunReader: reads back a run file written by RunWriter (layout in docs/output.md): its
// attributes, static grain data, walls and box, series, and any frame as a State<D> and its
// FrameContacts<D>, bit for bit as they were written (restarts, `from = "run.h5"`, analysis).
//
// The file is opened read-only with HDF5's default driver; it may still be being written (the
// writer takes no lock): the reader sees the frames and rows committed when it opened.
//
// What the reader counts, so that a file left by a killed run reads consistently:
//   frames        the frames 000000, 000001, … present, in a row;
//   series rows   the shortest length among /series/time and the named series (a kill during
//                 a commit can leave one series a row longer than another).
//
// Errors (RunFileError, naming the file): a missing file, a file that is not HDF5 or not a
// grains run, a layout newer than this build reads, a frame out of range, a read in the wrong
// dimension, a dataset of the wrong shape.
#include "core/boundary.hpp"
#include "core/frame_contacts.hpp"
#include "core/hdf5_file.hpp"
#include "core/method_history.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace grains {

class RunReader {
  public:
    explicit RunReader(const std::filesystem::path& file);

    const std::filesystem::path& path() const { return path_; }

    // Root attributes.
    int dimension() const { return dimension_; }
    const std::string& method() const { return method_; }
    const std::string& scene_text() const { return scene_text_; }
    // The --set overrides applied to the scene text, one per line (empty if none).
    const std::string& overrides() const { return overrides_; }
    const std::string& version() const { return version_; }
    // The run file this run continued (root attribute `from`), empty if none.
    const std::string& from() const { return from_; }
    // A staged run's stages 1, 2, …: their starts and overrides (one a line); empty if none.
    const std::vector<double>& stage_start() const { return stage_start_; }
    const std::vector<std::string>& stage_set() const { return stage_set_; }
    const std::string& status() const {
        return status_;
    } // "running", "completed", "interrupted", "failed: …"
    std::uint64_t seed() const { return seed_; }
    std::size_t grain_count() const { return grains_; }
    std::size_t wall_count() const { return walls_; }

    // Static data.
    GrainProperties grain_properties() const;
    template <int D>
    std::vector<Wall<D>> walls() const; // at t = 0
    template <int D>
    Box<D> box() const; // `defined` false when the run had no box

    // Frames.
    std::size_t frame_count() const { return frames_; }
    double frame_time(std::size_t frame) const;
    template <int D>
    State<D> read_state(std::size_t frame) const;
    template <int D>
    FrameContacts<D> read_contacts(std::size_t frame) const;
    // The method's history stored with the frame (core/method_history.hpp); empty if none.
    MethodHistory read_history(std::size_t frame) const;
    // A per-grain counter of the frame (ed: "collisions"), n values in the scene's order; throws
    // RunFileError if the frame has none of that name.
    std::vector<std::uint32_t> read_grain_counts(std::size_t frame, const std::string& name) const;
    // The names of the frame's per-grain counters, in the file's (alphabetical) link order: its
    // datasets of n unsigned 32-bit integers.
    std::vector<std::string> grain_count_names(std::size_t frame) const;

    // Series: the names given to the writer (without "time"), their common length, and one
    // series ("time" or a name) of that length.
    const std::vector<std::string>& series_names() const { return series_names_; }
    std::size_t series_length() const { return series_length_; }
    std::vector<double> read_series(std::string_view name) const;

  private:
    template <int D>
    void require_dimension(const char* call) const;
    hdf5::Handle open_frame(std::size_t frame) const;
    std::size_t count_frames() const;

    std::filesystem::path path_;
    hdf5::Handle file_;
    int dimension_ = 0;
    std::string method_;
    std::string scene_text_;
    std::string overrides_;
    std::string version_;
    std::string from_;
    std::vector<double> stage_start_;
    std::vector<std::string> stage_set_;
    std::string status_;
    std::uint64_t seed_ = 0;
    std::size_t grains_ = 0;
    std::size_t walls_ = 0;
    std::size_t frames_ = 0;
    std::vector<std::string> series_names_;
    std::size_t series_length_ = 0;
};

extern template std::vector<Wall<2>> RunReader::walls<2>() const;
extern template std::vector<Wall<3>> RunReader::walls<3>() const;
extern template Box<2> RunReader::box<2>() const;
extern template Box<3> RunReader::box<3>() const;
extern template State<2> RunReader::read_state<2>(std::size_t) const;
extern template State<3> RunReader::read_state<3>(std::size_t) const;
extern template FrameContacts<2> RunReader::read_contacts<2>(std::size_t) const;
extern template FrameContacts<3> RunReader::read_contacts<3>(std::size_t) const;

} // namespace grains
