#include "core/run_writer.hpp"

#include "core/xdmf.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace grains {

namespace {

using hdf5::check;
using hdf5::check_status;
using hdf5::Handle;

// The arrays of State and FrameContacts are written as they lie in memory: n × D doubles, …
static_assert(sizeof(Vec<2>) == 2 * sizeof(double) && sizeof(Vec<3>) == 3 * sizeof(double));
static_assert(sizeof(ImageCount<2>) == 2 * sizeof(std::int32_t) &&
              sizeof(ImageCount<3>) == 3 * sizeof(std::int32_t));
static_assert(sizeof(std::array<std::int32_t, 3>) == 3 * sizeof(std::int32_t));
static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));

// Rewrite the sidecar when the frames not yet listed reach 1/64 of those listed: its cost is
// then at most 64 grid entries (≈ 64 kB) per frame, whatever the number of frames (rewriting
// it at every frame costs O(frames²) over a run), and after a kill it lacks at most 1/64 of
// the frames (write_xdmf_sidecar() restores them from the file).
constexpr std::size_t sidecar_lag_divisor = 64;

[[noreturn]] void misuse(const std::filesystem::path& file, const std::string& what) {
    throw std::invalid_argument("run file '" + file.string() + "': " + what);
}

// A dataset of rows of shape `row` (none: one value a row), unlimited in the number of rows,
// chunked by chunk_rows rows, for one series or profile.
Handle create_rows(hid_t group, const char* name, std::span<const hsize_t> row,
                   std::size_t chunk_rows, const std::filesystem::path& file) {
    std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{chunk_rows};
    hsize_t row_size = 1;
    for (hsize_t extent : row) {
        dims.push_back(extent);
        max_dims.push_back(extent);
        chunk.push_back(extent);
        row_size *= extent;
    }
    // Chunks of about 8 KiB at least a row each, whatever the row's size.
    chunk[0] = std::max<hsize_t>(1, chunk_rows / row_size);
    const int rank = static_cast<int>(dims.size());
    Handle space(check(H5Screate_simple(rank, dims.data(), max_dims.data()), file,
                       "create a series dataspace"),
                 H5Sclose);
    Handle creation = hdf5::property_list(H5P_DATASET_CREATE, file);
    check_status(H5Pset_chunk(creation.get(), rank, chunk.data()), file, "set the series chunk");
    check_status(H5Pset_obj_track_times(creation.get(), 0), file, "disable time tracking");
    check_status(H5Pset_fill_time(creation.get(), H5D_FILL_TIME_NEVER), file,
                 "disable fill values");
    return Handle(check(H5Dcreate2(group, name, H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT,
                                   creation.get(), H5P_DEFAULT),
                        file, "create dataset " + std::string(name)),
                  H5Dclose);
}

Handle create_series(hid_t group, const char* name, std::size_t chunk_rows,
                     const std::filesystem::path& file) {
    return create_rows(group, name, {}, chunk_rows, file);
}

// Writes row `row` (values: the row's extents, row-major) of a dataset made by create_rows.
void append_row(hid_t dataset, std::size_t row, std::span<const double> values,
                const std::filesystem::path& file) {
    Handle space(check(H5Dget_space(dataset), file, "get a series dataspace"), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 1)));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    dims[0] = row + 1;
    check_status(H5Dset_extent(dataset, dims.data()), file, "extend a series");
    Handle extended(check(H5Dget_space(dataset), file, "get a series dataspace"), H5Sclose);
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = row;
    count[0] = 1;
    check_status(H5Sselect_hyperslab(extended.get(), H5S_SELECT_SET, start.data(), nullptr,
                                     count.data(), nullptr),
                 file, "select a series row");
    const std::array<hsize_t, 1> flat{values.size()};
    Handle memory(check(H5Screate_simple(1, flat.data(), nullptr), file, "create a dataspace"),
                  H5Sclose);
    check_status(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, memory.get(), extended.get(), H5P_DEFAULT,
                          values.data()),
                 file, "write a series row");
}

void append_value(hid_t dataset, std::size_t row, double value, const std::filesystem::path& file) {
    append_row(dataset, row, std::span<const double>(&value, 1), file);
}

template <int D>
void check_frame(const std::filesystem::path& file, std::size_t grains, std::size_t walls,
                 std::size_t bodies, const State<D>& s, const FrameContacts<D>& c) {
    if (s.position.size() != grains || s.velocity.size() != grains ||
        s.angular_velocity.size() != grains || s.orientation.size() != grains ||
        s.image.size() != grains) {
        misuse(file, "state arrays must have one entry per grain (" + std::to_string(grains) + ")");
    }
    if (s.wall_point.size() != walls || s.wall_velocity.size() != walls ||
        s.wall_force.size() != walls) {
        misuse(file,
               "state.wall_point, wall_velocity and wall_force must have one entry per wall (" +
                   std::to_string(walls) + ")");
    }
    if (s.body_displacement.size() != bodies || s.body_velocity.size() != bodies ||
        s.body_force.size() != bodies || s.body_torque.size() != bodies) {
        misuse(file, "state.body_* arrays must have one entry per rigid body (" +
                         std::to_string(bodies) + ")");
    }
    if (!std::isfinite(s.time)) {
        misuse(file, "state.time must be finite");
    }
    const std::size_t m = c.size();
    if (c.j.size() != m || c.shift.size() != m || c.normal.size() != m || c.force.size() != m) {
        misuse(file, "contact arrays i, j, shift, normal, force must have the same length");
    }
    if ((!c.gap.empty() && c.gap.size() != m) || (!c.status.empty() && c.status.size() != m) ||
        (!c.last_step_force.empty() && c.last_step_force.size() != m)) {
        misuse(file, "contact arrays gap, status and last_step_force must be empty or have one "
                     "entry a contact");
    }
    for (std::size_t k = 0; k < m; ++k) {
        if (c.i[k] >= grains || c.j[k] >= grains + walls) {
            misuse(file, "contact " + std::to_string(k) + ": i must be a grain and j a body");
        }
    }
    for (const std::uint8_t status : c.status) {
        if (status > 2) {
            misuse(file, "contact status must be 0 (open), 1 (sticking) or 2 (sliding)");
        }
    }
}

void check_grain_counts(const std::filesystem::path& file, std::size_t grains,
                        const FrameGrainCounts& counts) {
    static constexpr std::array<std::string_view, 15> taken = {
        "position",      "velocity",   "angular_velocity",
        "orientation",   "image",      "wall_point",
        "wall_velocity", "wall_force", "body_displacement",
        "body_velocity", "body_force", "body_torque",
        "cell",          "contacts",   "history"};
    for (std::size_t k = 0; k < counts.size(); ++k) {
        const std::string& name = counts[k].name;
        const bool clash = std::find(taken.begin(), taken.end(), name) != taken.end();
        bool repeated = false;
        for (std::size_t e = 0; e < k; ++e) {
            repeated = repeated || counts[e].name == name;
        }
        if (name.empty() || name.find('/') != std::string::npos || clash || repeated) {
            misuse(file, "per-grain counter name '" + name +
                             "': empty, with a '/', repeated or a dataset of the frame");
        }
        if (counts[k].values.size() != grains) {
            misuse(file, "per-grain counter '" + name + "' must have one entry per grain (" +
                             std::to_string(grains) + ")");
        }
    }
}

template <int D>
void write_cell(hid_t frame, const Cell<D>& cell, const std::filesystem::path& file) {
    Handle group = hdf5::create_group(frame, "cell", file);
    const hid_t g = group.get();
    std::array<std::int32_t, D> periodic{};
    for (int a = 0; a < D; ++a) {
        periodic[a] = cell.periodic[a] ? 1 : 0;
    }
    hdf5::write_attribute(g, "lower", std::span<const double>(cell.lower.data(), D), file);
    hdf5::write_attribute(g, "upper", std::span<const double>(cell.upper.data(), D), file);
    hdf5::write_attribute(g, "periodic", std::span<const std::int32_t>(periodic), file);
    hdf5::write_attribute(g, "length_rate", std::span<const double>(cell.length_rate.data(), D),
                          file);
    hdf5::write_attribute(g, "shear_rate", cell.shear_rate, file);
    hdf5::write_attribute(g, "shear_offset", cell.shear_offset, file);
    hdf5::write_integer_attribute(g, "shear_wraps", cell.shear_wraps, file);
    hdf5::write_attribute(g, "measured_stress",
                          std::span<const double>(cell.measured_stress.data(), D), file);
    check_status(group.close(), file, "close group cell");
}

void write_history(hid_t frame, const MethodHistory& history, hid_t dcpl,
                   const std::filesystem::path& file) {
    Handle group = hdf5::create_group(frame, "history", file);
    const hid_t g = group.get();
    hdf5::write_attribute(g, "method", history.method, file);
    const std::size_t m = history.keys.size();
    std::vector<std::uint32_t> i(m), j(m);
    std::vector<std::int32_t> image(3 * m);
    for (std::size_t c = 0; c < m; ++c) {
        i[c] = history.keys[c].i;
        j[c] = history.keys[c].j;
        for (std::size_t a = 0; a < 3; ++a) {
            image[3 * c + a] = history.keys[c].image[a];
        }
    }
    hdf5::write_dataset(g, "key_i", H5T_NATIVE_UINT32, m, 0, i.data(), dcpl, file);
    hdf5::write_dataset(g, "key_j", H5T_NATIVE_UINT32, m, 0, j.data(), dcpl, file);
    hdf5::write_dataset(g, "key_image", H5T_NATIVE_INT32, m, 3, image.data(), dcpl, file);
    for (const HistoryArray& a : history.arrays) {
        if (a.name.empty() || a.name.find('/') != std::string::npos ||
            a.name.rfind("key_", 0) == 0 || a.columns == 0 || a.values.size() % a.columns != 0) {
            misuse(file, "history array '" + a.name +
                             "': empty name, a '/', a key_ prefix or a "
                             "size not a multiple of its columns");
        }
        hdf5::write_dataset(g, a.name.c_str(), H5T_NATIVE_DOUBLE, a.rows(), a.columns,
                            a.values.data(), dcpl, file);
    }
    check_status(group.close(), file, "close group history");
}

} // namespace

template <int D>
void RunWriter<D>::set_origin(const std::string& from, std::size_t frame, double time) {
    require_open("set_origin");
    const hdf5::QuietErrors quiet;
    hdf5::write_attribute(file_.get(), "from", from, path_);
    hdf5::write_integer_attribute(file_.get(), "from_frame", static_cast<std::int64_t>(frame),
                                  path_);
    hdf5::write_attribute(file_.get(), "from_time", time, path_);
    commit();
}

template <int D>
RunWriter<D>::RunWriter(const std::filesystem::path& file, const Scene<D>& scene,
                        std::string_view method, std::vector<std::string> series_names,
                        RunWriterOptions options)
    : path_(file), options_(std::move(options)), grains_(scene.grain_count()),
      walls_(scene.wall_count()), bodies_(scene.rigid_body_count()),
      series_names_(std::move(series_names)) {
    const hdf5::QuietErrors quiet;
    if (options_.series_chunk_rows == 0) {
        misuse(path_, "series_chunk_rows must be > 0");
    }
    for (std::size_t a = 0; a < series_names_.size(); ++a) {
        const std::string& name = series_names_[a];
        if (name.empty() || name == "time" || name.find('/') != std::string::npos ||
            name.find('.') == 0) {
            misuse(path_, "series name '" + name + "' is not allowed");
        }
        for (std::size_t b = 0; b < a; ++b) {
            if (series_names_[b] == name) {
                misuse(path_, "series name '" + name + "' given twice");
            }
        }
    }
    const GrainProperties& g = scene.grains;
    if (g.density.size() != grains_ || g.mass.size() != grains_ || g.inertia.size() != grains_ ||
        g.fixed.size() != grains_) {
        misuse(path_, "scene grain arrays of different lengths");
    }

    // Locked before H5Fcreate truncates the file: a second run must not cut the first's file.
    lock_ = RunFileLock(path_);

    // Format: the 1.8-compatible structures the commit order is written for, and a file that
    // only grows (freed space is dropped, never reused).
    Handle creation = hdf5::property_list(H5P_FILE_CREATE, path_);
    check_status(H5Pset_file_space_strategy(creation.get(), H5F_FSPACE_STRATEGY_NONE, 0, 1), path_,
                 "set the file space strategy");
    Handle access = hdf5::commit_driver_access(path_, options_.disk_events);
    check_status(H5Pset_libver_bounds(access.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V110), path_,
                 "set the format bounds");
    file_ = Handle(check(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, creation.get(), access.get()),
                         path_, "create the file"),
                   H5Fclose);
    const hid_t root = file_.get();

    hdf5::write_integer_attribute(root, "layout", run_file_layout, path_);
    hdf5::write_attribute(root, "method", method, path_);
    hdf5::write_integer_attribute(root, "dimension", D, path_);
    hdf5::write_attribute(root, "scene", scene.source_text, path_);
    std::string overrides;
    for (const std::string& o : scene.overrides) {
        overrides += (overrides.empty() ? "" : "\n") + o;
    }
    hdf5::write_attribute(root, "overrides", overrides, path_);
    hdf5::write_attribute(root, "version", GRAINS_VERSION, path_);
    hdf5::write_unsigned_attribute(root, "seed", scene.seed, path_);
    hdf5::write_integer_attribute(root, "grains", static_cast<std::int64_t>(grains_), path_);
    hdf5::write_integer_attribute(root, "walls", static_cast<std::int64_t>(walls_), path_);
    hdf5::write_attribute(root, "status", "running", path_);
    if (!scene.stages.empty()) {
        // Stage k (1, 2, …) starts at stage_start[k − 1] with the overrides stage_set[k − 1],
        // one a line (docs/output.md).
        std::vector<double> starts;
        std::vector<std::string> sets;
        for (const SceneStage<D>& stage : scene.stages) {
            starts.push_back(stage.start);
            std::string set;
            for (const std::string& o : stage.set) {
                set += (set.empty() ? "" : "\n") + o;
            }
            sets.push_back(set);
        }
        hdf5::write_attribute(root, "stage_start", std::span<const double>(starts), path_);
        hdf5::write_attribute(root, "stage_set", std::span<const std::string>(sets), path_);
    }

    frame_dataset_creation_ = hdf5::property_list(H5P_DATASET_CREATE, path_);
    const hid_t dcpl = frame_dataset_creation_.get();
    check_status(H5Pset_layout(dcpl, H5D_CONTIGUOUS), path_, "set a contiguous layout");
    check_status(H5Pset_obj_track_times(dcpl, 0), path_, "disable time tracking");
    check_status(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), path_, "disable fill values");

    {
        Handle group = hdf5::create_group(root, "grains", path_);
        const hid_t gid = group.get();
        hdf5::write_dataset(gid, "diameter", H5T_NATIVE_DOUBLE, grains_, 0, g.diameter.data(), dcpl,
                            path_);
        hdf5::write_dataset(gid, "density", H5T_NATIVE_DOUBLE, grains_, 0, g.density.data(), dcpl,
                            path_);
        hdf5::write_dataset(gid, "mass", H5T_NATIVE_DOUBLE, grains_, 0, g.mass.data(), dcpl, path_);
        hdf5::write_dataset(gid, "inertia", H5T_NATIVE_DOUBLE, grains_, 0, g.inertia.data(), dcpl,
                            path_);
        hdf5::write_dataset(gid, "fixed", H5T_NATIVE_UINT8, grains_, 0, g.fixed.data(), dcpl,
                            path_);
    }
    if (walls_ > 0) {
        Handle group = hdf5::create_group(root, "walls", path_);
        std::vector<Vec<D>> normal;
        std::vector<Vec<D>> velocity;
        std::vector<Vec<D>> point;
        for (const Wall<D>& w : scene.walls) {
            normal.push_back(w.normal);
            velocity.push_back(w.velocity);
            point.push_back(w.point);
        }
        hdf5::write_dataset(group.get(), "normal", H5T_NATIVE_DOUBLE, walls_, D, normal.data(),
                            dcpl, path_);
        hdf5::write_dataset(group.get(), "velocity", H5T_NATIVE_DOUBLE, walls_, D, velocity.data(),
                            dcpl, path_);
        hdf5::write_dataset(group.get(), "point", H5T_NATIVE_DOUBLE, walls_, D, point.data(), dcpl,
                            path_);
    }
    if (scene.box.defined) {
        Handle group = hdf5::create_group(root, "box", path_);
        std::array<std::int32_t, D> periodic{};
        for (int a = 0; a < D; ++a) {
            periodic[a] = scene.box.periodic[a] ? 1 : 0;
        }
        hdf5::write_attribute(group.get(), "lower",
                              std::span<const double>(scene.box.lower.data(), D), path_);
        hdf5::write_attribute(group.get(), "upper",
                              std::span<const double>(scene.box.upper.data(), D), path_);
        hdf5::write_attribute(group.get(), "periodic", std::span<const std::int32_t>(periodic),
                              path_);
    }
    {
        Handle group = hdf5::create_group(root, "series", path_);
        hdf5::write_attribute(group.get(), "names", std::span<const std::string>(series_names_),
                              path_);
        series_.push_back(create_series(group.get(), "time", options_.series_chunk_rows, path_));
        for (const std::string& name : series_names_) {
            series_.push_back(
                create_series(group.get(), name.c_str(), options_.series_chunk_rows, path_));
        }
    }
    frames_group_ = hdf5::create_group(root, "frames", path_);
    commit();
    if (options_.sidecar) {
        // A sidecar left by an earlier run of the same name would describe frames the new
        // file does not have.
        std::error_code ignored;
        std::filesystem::remove(xdmf_sidecar_path(path_), ignored);
    }
}

template <int D>
RunWriter<D>::~RunWriter() {
    if (file_.valid() && !finished_) {
        try {
            finish("failed: the run stopped before the writer was finished");
        } catch (...) {
            // Nothing more can be done from a destructor: the file holds its last commit.
        }
    }
}

template <int D>
void RunWriter<D>::require_open(const char* call) const {
    if (finished_ || !file_.valid()) {
        throw std::logic_error("run file '" + path_.string() + "': " + call + " after finish()");
    }
}

template <int D>
void RunWriter<D>::commit() {
    check_status(H5Fflush(file_.get(), H5F_SCOPE_LOCAL), path_, "commit to the file");
}

template <int D>
void RunWriter<D>::append_series(double time, std::span<const double> values) {
    require_open("append_series");
    const hdf5::QuietErrors quiet;
    if (values.size() != series_names_.size()) {
        misuse(path_, "append_series: " + std::to_string(values.size()) + " values for " +
                          std::to_string(series_names_.size()) + " series");
    }
    append_value(series_[0].get(), series_rows_, time, path_);
    for (std::size_t a = 0; a < values.size(); ++a) {
        append_value(series_[a + 1].get(), series_rows_, values[a], path_);
    }
    for (std::size_t t = 0; t < tensors_.size(); ++t) {
        append_row(tensor_datasets_[t].get(), series_rows_,
                   values.subspan(tensors_[t].first, static_cast<std::size_t>(D * D)), path_);
    }
    commit();
    ++series_rows_;
}

template <int D>
void RunWriter<D>::add_tensor_series(std::span<const TensorSeries> tensors) {
    require_open("add_tensor_series");
    if (series_rows_ > 0) {
        misuse(path_, "add_tensor_series after the first row");
    }
    const hdf5::QuietErrors quiet;
    Handle group(check(H5Gopen2(file_.get(), "series", H5P_DEFAULT), path_, "open /series"),
                 H5Gclose);
    const std::array<hsize_t, 2> shape{D, D};
    for (const TensorSeries& t : tensors) {
        if (t.first + D * D > series_names_.size()) {
            misuse(path_, "tensor series '" + t.name + "' runs past the series");
        }
        for (const std::string& name : series_names_) {
            if (name == t.name) {
                misuse(path_, "tensor series '" + t.name + "' has the name of a series");
            }
        }
        tensors_.push_back(t);
        tensor_datasets_.push_back(
            create_rows(group.get(), t.name.c_str(), shape, options_.series_chunk_rows, path_));
    }
    commit();
}

template <int D>
void RunWriter<D>::add_profiles(std::size_t layers, int axis) {
    require_open("add_profiles");
    const hdf5::QuietErrors quiet;
    if (layers == 0 || profiles_group_.valid()) {
        misuse(path_, "add_profiles: no layers, or profiles added twice");
    }
    profiles_group_ = hdf5::create_group(file_.get(), "profiles", path_);
    hdf5::write_integer_attribute(profiles_group_.get(), "axis", axis, path_);
    hdf5::write_integer_attribute(profiles_group_.get(), "layers",
                                  static_cast<std::int64_t>(layers), path_);
    const hid_t g = profiles_group_.get();
    const std::size_t rows = options_.series_chunk_rows;
    const std::array<hsize_t, 1> layer{layers};
    const std::array<hsize_t, 2> vector{layers, D};
    const std::array<hsize_t, 3> tensor{layers, D, D};
    profile_datasets_.clear();
    profile_datasets_.push_back(create_rows(g, "time", {}, rows, path_));
    profile_datasets_.push_back(create_rows(g, "lower", {}, rows, path_));
    profile_datasets_.push_back(create_rows(g, "upper", {}, rows, path_));
    profile_datasets_.push_back(create_rows(g, "solid_fraction", layer, rows, path_));
    profile_datasets_.push_back(create_rows(g, "velocity", vector, rows, path_));
    profile_datasets_.push_back(create_rows(g, "velocity_fluctuation", layer, rows, path_));
    profile_datasets_.push_back(create_rows(g, "stress", tensor, rows, path_));
    profile_datasets_.push_back(create_rows(g, "inertial_number", layer, rows, path_));
    profile_layers_ = layers;
    commit();
}

template <int D>
void RunWriter<D>::append_profiles(double time, const Profiles<D>& p) {
    require_open("append_profiles");
    const hdf5::QuietErrors quiet;
    if (!profiles_group_.valid() || p.size() != profile_layers_) {
        misuse(path_, "append_profiles: " + std::to_string(p.size()) + " layers for " +
                          std::to_string(profile_layers_));
    }
    const std::size_t N = profile_layers_;
    append_value(profile_datasets_[0].get(), profile_rows_, time, path_);
    append_value(profile_datasets_[1].get(), profile_rows_, p.lower, path_);
    append_value(profile_datasets_[2].get(), profile_rows_, p.upper, path_);
    append_row(profile_datasets_[3].get(), profile_rows_, p.solid_fraction, path_);
    profile_buffer_.resize(N * D * D);
    for (std::size_t k = 0; k < N; ++k) {
        for (int a = 0; a < D; ++a) {
            profile_buffer_[k * D + static_cast<std::size_t>(a)] = p.velocity[k][a];
        }
    }
    append_row(profile_datasets_[4].get(), profile_rows_,
               std::span<const double>(profile_buffer_.data(), N * D), path_);
    append_row(profile_datasets_[5].get(), profile_rows_, p.velocity_fluctuation, path_);
    for (std::size_t k = 0; k < N; ++k) {
        for (int a = 0; a < D; ++a) {
            for (int b = 0; b < D; ++b) {
                profile_buffer_[(k * D + static_cast<std::size_t>(a)) * D +
                                static_cast<std::size_t>(b)] = p.stress[k](a, b);
            }
        }
    }
    append_row(profile_datasets_[6].get(), profile_rows_, profile_buffer_, path_);
    append_row(profile_datasets_[7].get(), profile_rows_, p.inertial_number, path_);
    commit();
    ++profile_rows_;
}

template <int D>
void RunWriter<D>::write_frame(const State<D>& state, const FrameContacts<D>& contacts,
                               const FrameGrainCounts& counts, const MethodHistory& history) {
    require_open("write_frame");
    const hdf5::QuietErrors quiet;
    check_frame<D>(path_, grains_, walls_, bodies_, state, contacts);
    check_grain_counts(path_, grains_, counts);
    const std::size_t n = grains_;
    const hid_t dcpl = frame_dataset_creation_.get();
    const std::string name = frame_group_name(frame_times_.size());
    {
        Handle frame = hdf5::create_group(frames_group_.get(), name.c_str(), path_);
        const hid_t f = frame.get();
        hdf5::write_attribute(f, "time", state.time, path_);
        hdf5::write_dataset(f, "position", H5T_NATIVE_DOUBLE, n, D, state.position.data(), dcpl,
                            path_);
        hdf5::write_dataset(f, "velocity", H5T_NATIVE_DOUBLE, n, D, state.velocity.data(), dcpl,
                            path_);
        if constexpr (D == 2) {
            hdf5::write_dataset(f, "angular_velocity", H5T_NATIVE_DOUBLE, n, 1,
                                state.angular_velocity.data(), dcpl, path_);
            hdf5::write_dataset(f, "orientation", H5T_NATIVE_DOUBLE, n, 1, state.orientation.data(),
                                dcpl, path_);
        } else {
            hdf5::write_dataset(f, "angular_velocity", H5T_NATIVE_DOUBLE, n, 3,
                                state.angular_velocity.data(), dcpl, path_);
            orientation_wxyz_.resize(4 * n);
            for (std::size_t g = 0; g < n; ++g) {
                const Eigen::Quaterniond& q = state.orientation[g];
                orientation_wxyz_[4 * g + 0] = q.w();
                orientation_wxyz_[4 * g + 1] = q.x();
                orientation_wxyz_[4 * g + 2] = q.y();
                orientation_wxyz_[4 * g + 3] = q.z();
            }
            hdf5::write_dataset(f, "orientation", H5T_NATIVE_DOUBLE, n, 4, orientation_wxyz_.data(),
                                dcpl, path_);
        }
        hdf5::write_dataset(f, "image", H5T_NATIVE_INT32, n, D, state.image.data(), dcpl, path_);
        // The boundary's state: (walls × D) and (bodies × D) doubles, a body's torque (bodies × 1
        // or 3).
        const std::pair<const char*, const std::vector<Vec<D>>*> wall_arrays[] = {
            {"wall_point", &state.wall_point},
            {"wall_velocity", &state.wall_velocity},
            {"wall_force", &state.wall_force}};
        const std::pair<const char*, const std::vector<Vec<D>>*> body_arrays[] = {
            {"body_displacement", &state.body_displacement},
            {"body_velocity", &state.body_velocity},
            {"body_force", &state.body_force}};
        for (const auto& [array, values] : wall_arrays) {
            if (walls_ > 0) {
                hdf5::write_dataset(f, array, H5T_NATIVE_DOUBLE, walls_, D, values->data(), dcpl,
                                    path_);
            }
        }
        for (const auto& [array, values] : body_arrays) {
            if (bodies_ > 0) {
                hdf5::write_dataset(f, array, H5T_NATIVE_DOUBLE, bodies_, D, values->data(), dcpl,
                                    path_);
            }
        }
        if (bodies_ > 0) {
            hdf5::write_dataset(f, "body_torque", H5T_NATIVE_DOUBLE, bodies_, D == 2 ? 1 : 3,
                                state.body_torque.data(), dcpl, path_);
        }
        write_cell<D>(f, state.cell, path_);
        if (!history.empty()) {
            write_history(f, history, dcpl, path_);
        }

        for (const GrainCounts& g : counts) {
            hdf5::write_dataset(f, g.name.c_str(), H5T_NATIVE_UINT32, n, 0, g.values.data(), dcpl,
                                path_);
        }

        Handle group = hdf5::create_group(f, "contacts", path_);
        const hid_t c = group.get();
        const std::size_t m = contacts.size();
        hdf5::write_dataset(c, "i", H5T_NATIVE_UINT32, m, 0, contacts.i.data(), dcpl, path_);
        hdf5::write_dataset(c, "j", H5T_NATIVE_UINT32, m, 0, contacts.j.data(), dcpl, path_);
        hdf5::write_dataset(c, "shift", H5T_NATIVE_INT32, m, D, contacts.shift.data(), dcpl, path_);
        hdf5::write_dataset(c, "normal", H5T_NATIVE_DOUBLE, m, D, contacts.normal.data(), dcpl,
                            path_);
        hdf5::write_dataset(c, "force", H5T_NATIVE_DOUBLE, m, D, contacts.force.data(), dcpl,
                            path_);
        if (!contacts.gap.empty() || m == 0) {
            hdf5::write_dataset(c, "gap", H5T_NATIVE_DOUBLE, m, 0, contacts.gap.data(), dcpl,
                                path_);
        }
        if (!contacts.status.empty() || m == 0) {
            hdf5::write_dataset(c, "status", H5T_NATIVE_UINT8, m, 0, contacts.status.data(), dcpl,
                                path_);
        }
        if (!contacts.last_step_force.empty()) {
            hdf5::write_dataset(c, "last_step_force", H5T_NATIVE_DOUBLE, m, D,
                                contacts.last_step_force.data(), dcpl, path_);
        }
        check_status(group.close(), path_, "close group contacts");
        check_status(frame.close(), path_, "close frame " + name);
    }
    commit();
    frame_times_.push_back(state.time);
    std::vector<std::string>& names = frame_counters_.emplace_back();
    for (const GrainCounts& g : counts) {
        names.push_back(g.name);
    }
    if (options_.sidecar) {
        write_sidecar_if_due();
    }
}

template <int D>
void RunWriter<D>::finish(std::string_view status) {
    require_open("finish");
    const hdf5::QuietErrors quiet;
    if (status != "completed" && status != "interrupted" && status.substr(0, 8) != "failed: ") {
        misuse(path_,
               "finish: status must be \"completed\", \"interrupted\" or \"failed: <message>\", "
               "not \"" +
                   std::string(status) + "\"");
    }
    finished_ = true;
    hdf5::write_attribute(file_.get(), "status", status, path_);
    series_.clear();
    tensor_datasets_.clear();
    profile_datasets_.clear();
    profiles_group_.reset();
    frames_group_.reset();
    frame_dataset_creation_.reset();
    check_status(file_.close(), path_, "close the file");
    lock_.release();
    if (options_.sidecar) {
        write_sidecar();
    }
}

template <int D>
hdf5::CommitStatistics RunWriter<D>::commit_statistics() const {
    require_open("commit_statistics");
    return hdf5::commit_statistics(file_.get(), path_);
}

template <int D>
void RunWriter<D>::write_sidecar_if_due() {
    const std::size_t frames = frame_times_.size();
    if (frames - sidecar_frames_ >=
        std::max<std::size_t>(1, sidecar_frames_ / sidecar_lag_divisor)) {
        write_sidecar();
    }
}

template <int D>
void RunWriter<D>::write_sidecar() {
    if (!xdmf_sidecar_useful(grains_, frame_times_.size())) {
        return;
    }
    const std::string text =
        xdmf_document(D, grains_, path_.filename().string(), frame_times_, frame_counters_);
    write_file_atomically(xdmf_sidecar_path(path_), text);
    sidecar_frames_ = frame_times_.size();
}

template class RunWriter<2>;
template class RunWriter<3>;

} // namespace grains
