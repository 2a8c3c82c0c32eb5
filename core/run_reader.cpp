#include "core/run_reader.hpp"

#include "core/run_layout.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <system_error>

namespace grains {

namespace {

using hdf5::check;
using hdf5::check_status;
using hdf5::Handle;

[[noreturn]] void not_a_run(const std::filesystem::path& file, const std::string& why) {
    throw RunFileError("run file '" + file.string() + "' is not a grains run: " + why);
}

[[noreturn]] void bad_file(const std::filesystem::path& file, const std::string& why) {
    throw RunFileError("run file '" + file.string() + "': " + why);
}

std::size_t series_rows(hid_t group, const char* name, const std::filesystem::path& file) {
    if (!hdf5::link_exists(group, name)) {
        bad_file(file, std::string("series /series/") + name + " is missing");
    }
    const std::vector<hsize_t> shape = hdf5::dataset_shape(group, name, file);
    if (shape.size() != 1) {
        bad_file(file, std::string("series /series/") + name + " is not 1-D");
    }
    return static_cast<std::size_t>(shape[0]);
}

std::size_t nonnegative(std::int64_t value, const char* name, const std::filesystem::path& file) {
    if (value < 0) {
        bad_file(file, std::string("attribute '") + name + "' is negative");
    }
    return static_cast<std::size_t>(value);
}

} // namespace

RunReader::RunReader(const std::filesystem::path& file) : path_(file) {
    const hdf5::QuietErrors quiet;
    std::error_code error;
    if (!std::filesystem::exists(file, error)) {
        throw RunFileError("run file '" + file.string() + "' does not exist");
    }
    if (!std::filesystem::is_regular_file(file, error)) {
        throw RunFileError("run file '" + file.string() + "' is not a regular file");
    }
    if (H5Fis_hdf5(file.c_str()) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        throw RunFileError("run file '" + file.string() + "' is not an HDF5 file");
    }
    file_ =
        Handle(check(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path_, "open the file"),
               H5Fclose);
    const hid_t root = file_.get();
    if (!hdf5::attribute_exists(root, "layout")) {
        not_a_run(path_, "no 'layout' attribute at the root");
    }
    const std::int64_t layout = hdf5::read_integer_attribute(root, "layout", path_);
    if (layout < 1 || layout > run_file_layout) {
        bad_file(path_, "layout " + std::to_string(layout) + ", this build reads layouts 1 to " +
                            std::to_string(run_file_layout));
    }
    const std::int64_t dimension = hdf5::read_integer_attribute(root, "dimension", path_);
    if (dimension != 2 && dimension != 3) {
        bad_file(path_, "dimension " + std::to_string(dimension) + ", expected 2 or 3");
    }
    dimension_ = static_cast<int>(dimension);
    method_ = hdf5::read_string_attribute(root, "method", path_);
    scene_text_ = hdf5::read_string_attribute(root, "scene", path_);
    overrides_ = hdf5::read_string_attribute(root, "overrides", path_);
    version_ = hdf5::read_string_attribute(root, "version", path_);
    status_ = hdf5::read_string_attribute(root, "status", path_);
    if (hdf5::attribute_exists(root, "from")) {
        from_ = hdf5::read_string_attribute(root, "from", path_);
    }
    if (hdf5::attribute_exists(root, "stage_start")) {
        stage_start_ = hdf5::read_double_array_attribute(root, "stage_start", path_);
        stage_set_ = hdf5::read_string_array_attribute(root, "stage_set", path_);
    }
    seed_ = hdf5::read_unsigned_attribute(root, "seed", path_);
    grains_ = nonnegative(hdf5::read_integer_attribute(root, "grains", path_), "grains", path_);
    walls_ = nonnegative(hdf5::read_integer_attribute(root, "walls", path_), "walls", path_);
    for (const char* group : {"grains", "series", "frames"}) {
        if (!hdf5::link_exists(root, group)) {
            not_a_run(path_, std::string("no /") + group + " group");
        }
    }

    const Handle series = hdf5::open_group(root, "series", path_);
    series_names_ = hdf5::read_string_array_attribute(series.get(), "names", path_);
    series_length_ = series_rows(series.get(), "time", path_);
    for (const std::string& name : series_names_) {
        series_length_ = std::min(series_length_, series_rows(series.get(), name.c_str(), path_));
    }
    frames_ = count_frames();
}

std::size_t RunReader::count_frames() const {
    const Handle frames = hdf5::open_group(file_.get(), "frames", path_);
    H5G_info_t info{};
    check_status(H5Gget_info(frames.get(), &info), path_, "count the frames");
    // The link count is the answer when frames 0 … count−1 are there and no more; during a
    // commit that splits a B-tree node, a killed writer can leave a node's moved entries
    // listed twice, and then the frames are counted one by one.
    const auto links = static_cast<std::size_t>(info.nlinks);
    if (links == 0) {
        return 0;
    }
    if (hdf5::link_exists(frames.get(), frame_group_name(links - 1).c_str()) &&
        !hdf5::link_exists(frames.get(), frame_group_name(links).c_str())) {
        return links;
    }
    std::size_t count = 0;
    while (hdf5::link_exists(frames.get(), frame_group_name(count).c_str())) {
        ++count;
    }
    return count;
}

Handle RunReader::open_frame(std::size_t frame) const {
    if (frame >= frames_) {
        bad_file(path_, "frame " + std::to_string(frame) + " requested, the file holds " +
                            std::to_string(frames_) + " frames");
    }
    const Handle frames = hdf5::open_group(file_.get(), "frames", path_);
    return hdf5::open_group(frames.get(), frame_group_name(frame).c_str(), path_);
}

template <int D>
void RunReader::require_dimension(const char* call) const {
    if (D != dimension_) {
        bad_file(path_, "holds a " + std::to_string(dimension_) + "D run, " + call + "<" +
                            std::to_string(D) + "> reads " + std::to_string(D) + "D");
    }
}

GrainProperties RunReader::grain_properties() const {
    const hdf5::QuietErrors quiet;
    const Handle group = hdf5::open_group(file_.get(), "grains", path_);
    GrainProperties g;
    std::vector<double>* arrays[] = {&g.diameter, &g.density, &g.mass, &g.inertia};
    const char* names[] = {"diameter", "density", "mass", "inertia"};
    for (std::size_t a = 0; a < 4; ++a) {
        arrays[a]->resize(grains_);
        hdf5::read_dataset(group.get(), names[a], H5T_NATIVE_DOUBLE, grains_, 0, arrays[a]->data(),
                           path_);
    }
    g.fixed.resize(grains_);
    hdf5::read_dataset(group.get(), "fixed", H5T_NATIVE_UINT8, grains_, 0, g.fixed.data(), path_);
    return g;
}

template <int D>
std::vector<Wall<D>> RunReader::walls() const {
    require_dimension<D>("walls");
    const hdf5::QuietErrors quiet;
    std::vector<Wall<D>> walls(walls_);
    if (walls_ == 0) {
        return walls;
    }
    const Handle group = hdf5::open_group(file_.get(), "walls", path_);
    std::vector<Vec<D>> normal(walls_);
    std::vector<Vec<D>> velocity(walls_);
    std::vector<Vec<D>> point(walls_);
    hdf5::read_dataset(group.get(), "normal", H5T_NATIVE_DOUBLE, walls_, D, normal.data(), path_);
    hdf5::read_dataset(group.get(), "velocity", H5T_NATIVE_DOUBLE, walls_, D, velocity.data(),
                       path_);
    hdf5::read_dataset(group.get(), "point", H5T_NATIVE_DOUBLE, walls_, D, point.data(), path_);
    for (std::size_t w = 0; w < walls_; ++w) {
        walls[w] = Wall<D>{point[w], normal[w], velocity[w]};
    }
    return walls;
}

template <int D>
Box<D> RunReader::box() const {
    require_dimension<D>("box");
    const hdf5::QuietErrors quiet;
    Box<D> box;
    if (!hdf5::link_exists(file_.get(), "box")) {
        return box;
    }
    const Handle group = hdf5::open_group(file_.get(), "box", path_);
    const std::vector<double> lower =
        hdf5::read_double_array_attribute(group.get(), "lower", path_);
    const std::vector<double> upper =
        hdf5::read_double_array_attribute(group.get(), "upper", path_);
    const std::vector<std::int32_t> periodic =
        hdf5::read_integer_array_attribute(group.get(), "periodic", path_);
    if (lower.size() != D || upper.size() != D || periodic.size() != D) {
        bad_file(path_, "box attributes must have " + std::to_string(D) + " entries");
    }
    box.defined = true;
    for (int a = 0; a < D; ++a) {
        box.lower[a] = lower[a];
        box.upper[a] = upper[a];
        box.periodic[a] = periodic[a] != 0;
    }
    return box;
}

double RunReader::frame_time(std::size_t frame) const {
    const hdf5::QuietErrors quiet;
    const Handle group = open_frame(frame);
    return hdf5::read_double_attribute(group.get(), "time", path_);
}

template <int D>
State<D> RunReader::read_state(std::size_t frame) const {
    require_dimension<D>("read_state");
    const hdf5::QuietErrors quiet;
    const Handle group = open_frame(frame);
    const hid_t f = group.get();
    const std::size_t n = grains_;
    State<D> s;
    s.resize(n, walls_);
    s.time = hdf5::read_double_attribute(f, "time", path_);
    hdf5::read_dataset(f, "position", H5T_NATIVE_DOUBLE, n, D, s.position.data(), path_);
    hdf5::read_dataset(f, "velocity", H5T_NATIVE_DOUBLE, n, D, s.velocity.data(), path_);
    if constexpr (D == 2) {
        hdf5::read_dataset(f, "angular_velocity", H5T_NATIVE_DOUBLE, n, 1,
                           s.angular_velocity.data(), path_);
        hdf5::read_dataset(f, "orientation", H5T_NATIVE_DOUBLE, n, 1, s.orientation.data(), path_);
    } else {
        hdf5::read_dataset(f, "angular_velocity", H5T_NATIVE_DOUBLE, n, 3,
                           s.angular_velocity.data(), path_);
        std::vector<double> wxyz(4 * n);
        hdf5::read_dataset(f, "orientation", H5T_NATIVE_DOUBLE, n, 4, wxyz.data(), path_);
        for (std::size_t g = 0; g < n; ++g) {
            s.orientation[g] =
                Eigen::Quaterniond(wxyz[4 * g], wxyz[4 * g + 1], wxyz[4 * g + 2], wxyz[4 * g + 3]);
        }
    }
    hdf5::read_dataset(f, "image", H5T_NATIVE_INT32, n, D, s.image.data(), path_);
    if (walls_ > 0) {
        hdf5::read_dataset(f, "wall_point", H5T_NATIVE_DOUBLE, walls_, D, s.wall_point.data(),
                           path_);
        // The boundary's state beyond wall_point, in the frames of builds that store it.
        if (hdf5::link_exists(f, "wall_velocity")) {
            hdf5::read_dataset(f, "wall_velocity", H5T_NATIVE_DOUBLE, walls_, D,
                               s.wall_velocity.data(), path_);
            hdf5::read_dataset(f, "wall_force", H5T_NATIVE_DOUBLE, walls_, D, s.wall_force.data(),
                               path_);
        }
    }
    if (hdf5::link_exists(f, "body_displacement")) {
        const std::vector<hsize_t> shape = hdf5::dataset_shape(f, "body_displacement", path_);
        const auto bodies = static_cast<std::size_t>(shape.empty() ? 0 : shape[0]);
        s.body_displacement.resize(bodies);
        s.body_velocity.resize(bodies);
        s.body_force.resize(bodies);
        s.body_torque.resize(bodies);
        hdf5::read_dataset(f, "body_displacement", H5T_NATIVE_DOUBLE, bodies, D,
                           s.body_displacement.data(), path_);
        hdf5::read_dataset(f, "body_velocity", H5T_NATIVE_DOUBLE, bodies, D, s.body_velocity.data(),
                           path_);
        hdf5::read_dataset(f, "body_force", H5T_NATIVE_DOUBLE, bodies, D, s.body_force.data(),
                           path_);
        hdf5::read_dataset(f, "body_torque", H5T_NATIVE_DOUBLE, bodies, D == 2 ? 1 : 3,
                           s.body_torque.data(), path_);
    }
    if (hdf5::link_exists(f, "cell")) {
        const Handle cell = hdf5::open_group(f, "cell", path_);
        const hid_t c = cell.get();
        const auto vector = [&](const char* name) {
            const std::vector<double> v = hdf5::read_double_array_attribute(c, name, path_);
            if (v.size() != D) {
                bad_file(path_, std::string("cell attribute ") + name + " of frame " +
                                    std::to_string(frame) + " must have " + std::to_string(D) +
                                    " entries");
            }
            return Vec<D>(Eigen::Map<const Vec<D>>(v.data()));
        };
        s.cell.lower = vector("lower");
        s.cell.upper = vector("upper");
        s.cell.length_rate = vector("length_rate");
        s.cell.measured_stress = vector("measured_stress");
        const std::vector<std::int32_t> periodic =
            hdf5::read_integer_array_attribute(c, "periodic", path_);
        if (periodic.size() != D) {
            bad_file(path_, "cell attribute periodic of frame " + std::to_string(frame) +
                                " must have " + std::to_string(D) + " entries");
        }
        for (int a = 0; a < D; ++a) {
            s.cell.periodic[a] = periodic[a] != 0;
        }
        s.cell.shear_rate = hdf5::read_double_attribute(c, "shear_rate", path_);
        s.cell.shear_offset = hdf5::read_double_attribute(c, "shear_offset", path_);
        s.cell.shear_wraps = hdf5::read_integer_attribute(c, "shear_wraps", path_);
    }
    return s;
}

template <int D>
FrameContacts<D> RunReader::read_contacts(std::size_t frame) const {
    require_dimension<D>("read_contacts");
    const hdf5::QuietErrors quiet;
    const Handle group = open_frame(frame);
    const Handle contacts = hdf5::open_group(group.get(), "contacts", path_);
    const hid_t c = contacts.get();
    const std::vector<hsize_t> shape = hdf5::dataset_shape(c, "i", path_);
    if (shape.size() != 1) {
        bad_file(path_, "contacts/i of frame " + std::to_string(frame) + " is not 1-D");
    }
    const auto m = static_cast<std::size_t>(shape[0]);
    FrameContacts<D> out;
    out.i.resize(m);
    out.j.resize(m);
    out.shift.resize(m);
    out.normal.resize(m);
    out.force.resize(m);
    hdf5::read_dataset(c, "i", H5T_NATIVE_UINT32, m, 0, out.i.data(), path_);
    hdf5::read_dataset(c, "j", H5T_NATIVE_UINT32, m, 0, out.j.data(), path_);
    hdf5::read_dataset(c, "shift", H5T_NATIVE_INT32, m, D, out.shift.data(), path_);
    hdf5::read_dataset(c, "normal", H5T_NATIVE_DOUBLE, m, D, out.normal.data(), path_);
    hdf5::read_dataset(c, "force", H5T_NATIVE_DOUBLE, m, D, out.force.data(), path_);
    if (hdf5::link_exists(c, "gap")) {
        out.gap.resize(m);
        hdf5::read_dataset(c, "gap", H5T_NATIVE_DOUBLE, m, 0, out.gap.data(), path_);
    }
    if (hdf5::link_exists(c, "status")) {
        out.status.resize(m);
        hdf5::read_dataset(c, "status", H5T_NATIVE_UINT8, m, 0, out.status.data(), path_);
    }
    if (hdf5::link_exists(c, "last_step_force")) {
        out.last_step_force.resize(m);
        hdf5::read_dataset(c, "last_step_force", H5T_NATIVE_DOUBLE, m, D,
                           out.last_step_force.data(), path_);
        out.interval_mean = true;
    }
    return out;
}

MethodHistory RunReader::read_history(std::size_t frame) const {
    const hdf5::QuietErrors quiet;
    const Handle group = open_frame(frame);
    MethodHistory history;
    if (!hdf5::link_exists(group.get(), "history")) {
        return history;
    }
    const Handle h = hdf5::open_group(group.get(), "history", path_);
    const hid_t g = h.get();
    history.method = hdf5::read_string_attribute(g, "method", path_);
    const std::vector<hsize_t> shape = hdf5::dataset_shape(g, "key_i", path_);
    if (shape.size() != 1) {
        bad_file(path_, "history/key_i of frame " + std::to_string(frame) + " is not 1-D");
    }
    const auto m = static_cast<std::size_t>(shape[0]);
    std::vector<std::uint32_t> i(m), j(m);
    std::vector<std::int32_t> image(3 * m);
    hdf5::read_dataset(g, "key_i", H5T_NATIVE_UINT32, m, 0, i.data(), path_);
    hdf5::read_dataset(g, "key_j", H5T_NATIVE_UINT32, m, 0, j.data(), path_);
    hdf5::read_dataset(g, "key_image", H5T_NATIVE_INT32, m, 3, image.data(), path_);
    history.keys.resize(m);
    for (std::size_t c = 0; c < m; ++c) {
        history.keys[c].i = i[c];
        history.keys[c].j = j[c];
        for (std::size_t a = 0; a < 3; ++a) {
            history.keys[c].image[a] = image[3 * c + a];
        }
    }
    std::vector<std::string> names;
    const auto per_link = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
    };
    hsize_t index = 0;
    if (H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, &index, per_link, &names) < 0) {
        bad_file(path_, "cannot list the history of frame " + std::to_string(frame));
    }
    for (const std::string& name : names) {
        if (name.rfind("key_", 0) == 0) {
            continue;
        }
        const std::vector<hsize_t> dims = hdf5::dataset_shape(g, name.c_str(), path_);
        if (dims.size() != 2) {
            bad_file(path_, "history/" + name + " of frame " + std::to_string(frame) +
                                " is not rows × columns");
        }
        HistoryArray& a = history.arrays.emplace_back();
        a.name = name;
        a.columns = static_cast<std::size_t>(dims[1]);
        a.values.resize(static_cast<std::size_t>(dims[0] * dims[1]));
        hdf5::read_dataset(g, name.c_str(), H5T_NATIVE_DOUBLE, static_cast<std::size_t>(dims[0]),
                           a.columns, a.values.data(), path_);
    }
    return history;
}

std::vector<std::uint32_t> RunReader::read_grain_counts(std::size_t frame,
                                                        const std::string& name) const {
    const hdf5::QuietErrors quiet;
    const Handle group = open_frame(frame);
    const hid_t f = group.get();
    if (name.empty() || name.find('/') != std::string::npos ||
        !hdf5::link_exists(f, name.c_str())) {
        bad_file(path_,
                 "frame " + std::to_string(frame) + " has no per-grain counter '" + name + "'");
    }
    const std::vector<hsize_t> shape = hdf5::dataset_shape(f, name.c_str(), path_);
    if (shape.size() != 1 || shape[0] != grains_) {
        bad_file(path_, name + " of frame " + std::to_string(frame) + " is not (" +
                            std::to_string(grains_) + ")");
    }
    std::vector<std::uint32_t> out(grains_);
    hdf5::read_dataset(f, name.c_str(), H5T_NATIVE_UINT32, grains_, 0, out.data(), path_);
    return out;
}

std::vector<std::string> RunReader::grain_count_names(std::size_t frame) const {
    const hdf5::QuietErrors quiet;
    const Handle group = open_frame(frame);
    struct Visit {
        std::size_t grains;
        std::vector<std::string> names;
    } visit{grains_, {}};
    // A link of the frame group is a counter when it is a dataset of shape (n) and of an unsigned
    // 4-byte integer type; position, velocity… are (n × k) doubles, contacts a group.
    const auto per_link = [](hid_t parent, const char* name, const H5L_info_t*,
                             void* data) -> herr_t {
        Visit& v = *static_cast<Visit*>(data);
        const Handle dataset(H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose);
        if (!dataset.valid()) {
            return 0; // a group (contacts): errors are quiet here
        }
        const Handle type(H5Dget_type(dataset.get()), H5Tclose);
        const Handle space(H5Dget_space(dataset.get()), H5Sclose);
        hsize_t dims[2] = {0, 0};
        const bool counter =
            H5Tget_class(type.get()) == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_NONE &&
            H5Tget_size(type.get()) == 4 && H5Sget_simple_extent_ndims(space.get()) == 1 &&
            H5Sget_simple_extent_dims(space.get(), dims, nullptr) == 1 && dims[0] == v.grains;
        if (counter) {
            v.names.emplace_back(name);
        }
        return 0;
    };
    hsize_t index = 0;
    if (H5Literate(group.get(), H5_INDEX_NAME, H5_ITER_INC, &index, per_link, &visit) < 0) {
        bad_file(path_, "cannot list the datasets of frame " + std::to_string(frame));
    }
    return visit.names;
}

std::vector<double> RunReader::read_series(std::string_view name) const {
    const hdf5::QuietErrors quiet;
    const bool known = name == "time" || std::find(series_names_.begin(), series_names_.end(),
                                                   name) != series_names_.end();
    if (!known) {
        std::string names = "time";
        for (const std::string& s : series_names_) {
            names += ", " + s;
        }
        bad_file(path_, "no series '" + std::string(name) + "' (series: " + names + ")");
    }
    const Handle group = hdf5::open_group(file_.get(), "series", path_);
    const std::string dataset_name(name);
    Handle dataset(check(H5Dopen2(group.get(), dataset_name.c_str(), H5P_DEFAULT), path_,
                         "open series /series/" + dataset_name),
                   H5Dclose);
    return hdf5::read_series_prefix(dataset.get(), series_length_, path_);
}

template std::vector<Wall<2>> RunReader::walls<2>() const;
template std::vector<Wall<3>> RunReader::walls<3>() const;
template Box<2> RunReader::box<2>() const;
template Box<3> RunReader::box<3>() const;
template State<2> RunReader::read_state<2>(std::size_t) const;
template State<3> RunReader::read_state<3>(std::size_t) const;
template FrameContacts<2> RunReader::read_contacts<2>(std::size_t) const;
template FrameContacts<3> RunReader::read_contacts<3>(std::size_t) const;

} // namespace grains
