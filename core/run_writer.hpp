#pragma once
// RunWriter<D>: writes one run to an HDF5 file, in the layout of docs/output.md:
//
//   /            attributes layout, method, dimension, scene, version, seed, grains, walls, status
//                (and from, from_frame, from_time for a continued run: set_origin; stage_start,
//                stage_set for a scene with stages)
//   /grains/     diameter, density, mass, inertia                              (n)
//   /walls/      normal, velocity, point (at t = 0)                            (walls × D)
//   /box         attributes lower, upper (D), periodic (D, int32)
//   /series/     time and one dataset per series name, appended row by row     (rows)
//   /frames/NNNNNN/  position, velocity, angular_velocity, orientation, image, wall_point,
//                    wall_velocity, wall_force, body_* (the boundary's state), cell/ (its
//                    geometry and rates as attributes), the method's per-grain counters (ed:
//                    collisions), contacts/{i, j, shift, normal, force, gap, status},
//                    history/ (the method's, for continuing the run: core/method_history.hpp)
//
// and rewrites the XDMF sidecar RUN.xdmf (core/xdmf.hpp) beside RUN.h5 for ParaView.
//
// Durability: every call that returns has been committed to the file (H5Fflush through the
// commit driver, core/hdf5_commit_driver.hpp). A process killed at any instant leaves a file
// that HDF5 opens, holding every frame and series row whose call returned, plus possibly the
// one being written, complete or absent, never partial. The file is valid from the moment the
// constructor returns (status "running", no frames).
//
// At an output instant, write the frame before the series row: then every row of
// /series/time has its frame, and after a kill the series is at most one row shorter than
// /frames.
#include "core/frame_contacts.hpp"
#include "core/frame_grain_counts.hpp"
#include "core/hdf5_commit_driver.hpp"
#include "core/hdf5_file.hpp"
#include "core/method_history.hpp"
#include "core/profiles.hpp"
#include "core/run_file_lock.hpp"
#include "core/run_layout.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace grains {

struct RunWriterOptions {
    std::size_t series_chunk_rows = 1024; // rows per chunk of the /series datasets (8 KiB)
    bool sidecar = true;                  // keep RUN.xdmf beside the file
    hdf5::DiskEventObserver disk_events;  // sees every write reaching the file, in order
};

template <int D>
class RunWriter {
  public:
    // Creates (truncates) `file`, writes the attributes and the static data of `scene` with
    // status "running", and commits. Throws RunFileError if the file cannot be created.
    RunWriter(const std::filesystem::path& file, const Scene<D>& scene, std::string_view method,
              std::vector<std::string> series_names, RunWriterOptions options = {});
    // If finish() was not called (an exception unwinds the run), marks the run failed.
    ~RunWriter();
    RunWriter(const RunWriter&) = delete;
    RunWriter& operator=(const RunWriter&) = delete;
    RunWriter(RunWriter&&) noexcept = default;
    RunWriter& operator=(RunWriter&&) noexcept = delete;

    // One row: the time, then one value per series name, in the order given at creation.
    void append_series(double time, std::span<const double> values);

    // Tensor-valued series: /series/<name> of shape (rows, D, D), holding at each row the D²
    // values of the series row from index `first` on (row-major: xx, xy, …), beside their 1-D
    // series. Before the first append_series.
    struct TensorSeries {
        std::string name;
        std::size_t first = 0;
    };
    void add_tensor_series(std::span<const TensorSeries> tensors);

    // The /profiles group: N layers across the gradient axis `axis` (docs/output.md); then one
    // append_profiles per output instant, before its series row.
    void add_profiles(std::size_t layers, int axis);
    void append_profiles(double time, const Profiles<D>& profiles);

    // The frame of `state` (at state.time), its contacts and the method's per-grain counters
    // (each of n values, named neither like a dataset of the frame nor with a '/'), then commit,
    // then the sidecar.
    // A non-empty history is stored as the frame's history group.
    void write_frame(const State<D>& state, const FrameContacts<D>& contacts,
                     const FrameGrainCounts& counts = {}, const MethodHistory& history = {});

    // The run continues another: root attributes from, from_frame, from_time.
    void set_origin(const std::string& from, std::size_t frame, double time);

    // "completed", "interrupted" (stopped by a signal) or "failed: <message>"; commits, writes the
    // complete sidecar and closes.
    void finish(std::string_view status);

    const std::filesystem::path& path() const { return path_; }
    std::size_t frame_count() const { return frame_times_.size(); }
    std::size_t series_length() const { return series_rows_; }
    const std::vector<std::string>& series_names() const { return series_names_; }
    hdf5::CommitStatistics commit_statistics() const;

  private:
    void require_open(const char* call) const;
    void commit();
    void write_sidecar_if_due();
    void write_sidecar();

    std::filesystem::path path_;
    RunWriterOptions options_;
    std::size_t grains_ = 0;
    std::size_t walls_ = 0;
    std::size_t bodies_ = 0;
    std::vector<std::string> series_names_;

    RunFileLock lock_; // before file_: released after the file is closed
    hdf5::Handle file_;
    hdf5::Handle frames_group_;
    hdf5::Handle frame_dataset_creation_; // contiguous, no fill, no time stamps
    std::vector<hdf5::Handle> series_;    // time, then the series in name order given
    std::size_t series_rows_ = 0;
    std::vector<TensorSeries> tensors_;
    std::vector<hdf5::Handle> tensor_datasets_;
    hdf5::Handle profiles_group_;
    std::vector<hdf5::Handle> profile_datasets_; // time, lower, upper, then the profiles
    std::size_t profile_layers_ = 0;
    std::size_t profile_rows_ = 0;
    std::vector<double> profile_buffer_;

    std::vector<double> frame_times_;
    std::vector<std::vector<std::string>> frame_counters_; // per frame, for the sidecar
    std::size_t sidecar_frames_ = 0;                       // frames listed in the sidecar on disk
    std::vector<double> orientation_wxyz_; // (n × 4) reused: Eigen stores x, y, z, w
    bool finished_ = false;
};

extern template class RunWriter<2>;
extern template class RunWriter<3>;

} // namespace grains
