#include "core/hdf5_file.hpp"

#include <array>
#include <cstdlib>
#include <sstream>

namespace grains::hdf5 {

QuietErrors::QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &saved_function_, &saved_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietErrors::~QuietErrors() {
    H5Eset_auto2(H5E_DEFAULT, saved_function_, saved_data_);
}

namespace {

herr_t collect_error(unsigned /*n*/, const H5E_error2_t* error, void* client) {
    std::string& text = *static_cast<std::string*>(client);
    if (!text.empty()) {
        text += "; ";
    }
    if (error->func_name != nullptr) {
        text += error->func_name;
        text += "(): ";
    }
    if (error->desc != nullptr && error->desc[0] != '\0') {
        // One line: HDF5 puts the ctime() of the failure, newline included, in some messages.
        for (const char* c = error->desc; *c != '\0'; ++c) {
            if (*c != '\n') {
                text += *c;
            }
        }
    } else {
        std::array<char, 256> minor{};
        if (H5Eget_msg(error->min_num, nullptr, minor.data(), minor.size()) > 0) {
            text += minor.data();
        }
    }
    return 0;
}

// Path of an object for messages ("/frames/000003"), "?" if HDF5 cannot tell.
std::string object_path(hid_t object) {
    const ssize_t length = H5Iget_name(object, nullptr, 0);
    if (length <= 0) {
        return "?";
    }
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    H5Iget_name(object, name.data(), name.size());
    name.resize(static_cast<std::size_t>(length));
    return name;
}

std::string child_path(hid_t parent, const char* name) {
    std::string path = object_path(parent);
    if (path.empty() || path.back() != '/') {
        path += '/';
    }
    return path + name;
}

Handle string_type(const std::filesystem::path& file) {
    Handle type(check(H5Tcopy(H5T_C_S1), file, "copy the string type"), H5Tclose);
    check_status(H5Tset_size(type.get(), H5T_VARIABLE), file, "make a variable-length string");
    check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "set the UTF-8 character set");
    return type;
}

Handle simple_space(std::span<const hsize_t> dims, const std::filesystem::path& file) {
    return Handle(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), file,
                        "create a dataspace"),
                  H5Sclose);
}

// Writes the attribute `name`, creating it, or replacing it when its type or shape differ.
// An attribute of the same type and shape is overwritten in place: its message keeps its
// place in the object header, and a variable-length string's old value stays in the global
// heap (HDF5 does not free it), so that an interrupted commit still finds the old value.
void put_attribute(hid_t object, const char* name, hid_t type, hid_t space, const void* data,
                   const std::filesystem::path& file) {
    const std::string what =
        "write attribute '" + std::string(name) + "' of " + object_path(object);
    if (H5Aexists(object, name) > 0) {
        Handle existing(check(H5Aopen(object, name, H5P_DEFAULT), file, what), H5Aclose);
        Handle existing_type(check(H5Aget_type(existing.get()), file, what), H5Tclose);
        Handle existing_space(check(H5Aget_space(existing.get()), file, what), H5Sclose);
        if (H5Tequal(existing_type.get(), type) > 0 &&
            H5Sextent_equal(existing_space.get(), space) > 0) {
            if (H5Sget_simple_extent_npoints(space) > 0) {
                check_status(H5Awrite(existing.get(), type, data), file, what);
            }
            return;
        }
        existing.reset();
        check_status(H5Adelete(object, name), file, what);
    }
    Handle attribute(
        check(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), file, what),
        H5Aclose);
    if (H5Sget_simple_extent_npoints(space) > 0) {
        check_status(H5Awrite(attribute.get(), type, data), file, what);
    }
}

void put_scalar_attribute(hid_t object, const char* name, hid_t type, const void* data,
                          const std::filesystem::path& file) {
    Handle space(check(H5Screate(H5S_SCALAR), file, "create a scalar dataspace"), H5Sclose);
    put_attribute(object, name, type, space.get(), data, file);
}

Handle open_attribute(hid_t object, const char* name, const std::filesystem::path& file) {
    if (H5Aexists(object, name) <= 0) {
        std::ostringstream message;
        message << "run file '" << file.string() << "': " << object_path(object)
                << " has no attribute '" << name << "'";
        throw RunFileError(message.str());
    }
    return Handle(check(H5Aopen(object, name, H5P_DEFAULT), file,
                        "open attribute '" + std::string(name) + "'"),
                  H5Aclose);
}

hssize_t attribute_points(hid_t attribute, const std::filesystem::path& file) {
    Handle space(check(H5Aget_space(attribute), file, "get an attribute's dataspace"), H5Sclose);
    const hssize_t points = H5Sget_simple_extent_npoints(space.get());
    if (points < 0) {
        fail(file, "count an attribute's elements");
    }
    return points;
}

template <class T>
T read_scalar_attribute(hid_t object, const char* name, hid_t type,
                        const std::filesystem::path& file) {
    Handle attribute = open_attribute(object, name, file);
    if (attribute_points(attribute.get(), file) != 1) {
        throw RunFileError("run file '" + file.string() + "': attribute '" + name + "' of " +
                           object_path(object) + " is not a single value");
    }
    T value{};
    check_status(H5Aread(attribute.get(), type, &value), file,
                 "read attribute '" + std::string(name) + "'");
    return value;
}

template <class T>
std::vector<T> read_array_attribute(hid_t object, const char* name, hid_t type,
                                    const std::filesystem::path& file) {
    Handle attribute = open_attribute(object, name, file);
    std::vector<T> values(static_cast<std::size_t>(attribute_points(attribute.get(), file)));
    if (!values.empty()) {
        check_status(H5Aread(attribute.get(), type, values.data()), file,
                     "read attribute '" + std::string(name) + "'");
    }
    return values;
}

std::string shape_text(std::span<const hsize_t> dims) {
    std::string text = "(";
    for (std::size_t a = 0; a < dims.size(); ++a) {
        text += (a == 0 ? "" : " × ") + std::to_string(dims[a]);
    }
    return text + ")";
}

} // namespace

std::string error_stack() {
    std::string text;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &text);
    H5Eclear2(H5E_DEFAULT);
    return text;
}

void fail(const std::filesystem::path& file, std::string_view what) {
    std::string message = "run file '" + file.string() + "': cannot " + std::string(what);
    const std::string stack = error_stack();
    if (!stack.empty()) {
        // The innermost cause first (a full disk, a missing folder…), HDF5's path to it after.
        const std::size_t last = stack.rfind("; ");
        const std::string innermost = stack.substr(last == std::string::npos ? 0 : last + 2);
        const std::size_t function_end = innermost.find("(): ");
        message +=
            ": " +
            (function_end == std::string::npos ? innermost : innermost.substr(function_end + 4)) +
            " (HDF5: " + stack + ")";
    }
    throw RunFileError(message);
}

Handle property_list(hid_t cls, const std::filesystem::path& file) {
    return Handle(check(H5Pcreate(cls), file, "create a property list"), H5Pclose);
}

Handle create_group(hid_t parent, const char* name, const std::filesystem::path& file) {
    // Without modification times, the same run writes the same bytes.
    Handle creation = property_list(H5P_GROUP_CREATE, file);
    check_status(H5Pset_obj_track_times(creation.get(), 0), file, "disable time tracking");
    return Handle(check(H5Gcreate2(parent, name, H5P_DEFAULT, creation.get(), H5P_DEFAULT), file,
                        "create group " + child_path(parent, name)),
                  H5Gclose);
}

Handle open_group(hid_t parent, const char* name, const std::filesystem::path& file) {
    return Handle(
        check(H5Gopen2(parent, name, H5P_DEFAULT), file, "open group " + child_path(parent, name)),
        H5Gclose);
}

bool link_exists(hid_t parent, const char* name) {
    return H5Lexists(parent, name, H5P_DEFAULT) > 0;
}

void write_attribute(hid_t object, const char* name, std::string_view value,
                     const std::filesystem::path& file) {
    const Handle type = string_type(file);
    const std::string text(value);
    const char* data = text.c_str();
    put_scalar_attribute(object, name, type.get(), &data, file);
}

void write_attribute(hid_t object, const char* name, double value,
                     const std::filesystem::path& file) {
    put_scalar_attribute(object, name, H5T_NATIVE_DOUBLE, &value, file);
}

void write_integer_attribute(hid_t object, const char* name, std::int64_t value,
                             const std::filesystem::path& file) {
    put_scalar_attribute(object, name, H5T_NATIVE_INT64, &value, file);
}

void write_unsigned_attribute(hid_t object, const char* name, std::uint64_t value,
                              const std::filesystem::path& file) {
    put_scalar_attribute(object, name, H5T_NATIVE_UINT64, &value, file);
}

void write_attribute(hid_t object, const char* name, std::span<const double> values,
                     const std::filesystem::path& file) {
    const std::array<hsize_t, 1> dims{values.size()};
    const Handle space = simple_space(dims, file);
    put_attribute(object, name, H5T_NATIVE_DOUBLE, space.get(), values.data(), file);
}

void write_attribute(hid_t object, const char* name, std::span<const std::int32_t> values,
                     const std::filesystem::path& file) {
    const std::array<hsize_t, 1> dims{values.size()};
    const Handle space = simple_space(dims, file);
    put_attribute(object, name, H5T_NATIVE_INT32, space.get(), values.data(), file);
}

void write_attribute(hid_t object, const char* name, std::span<const std::string> values,
                     const std::filesystem::path& file) {
    const Handle type = string_type(file);
    std::vector<const char*> data;
    data.reserve(values.size());
    for (const std::string& value : values) {
        data.push_back(value.c_str());
    }
    const std::array<hsize_t, 1> dims{values.size()};
    const Handle space = simple_space(dims, file);
    put_attribute(object, name, type.get(), space.get(), data.data(), file);
}

bool attribute_exists(hid_t object, const char* name) {
    return H5Aexists(object, name) > 0;
}

std::string read_string_attribute(hid_t object, const char* name,
                                  const std::filesystem::path& file) {
    Handle attribute = open_attribute(object, name, file);
    const std::string what = "read attribute '" + std::string(name) + "'";
    Handle stored(check(H5Aget_type(attribute.get()), file, what), H5Tclose);
    if (H5Tget_class(stored.get()) != H5T_STRING || attribute_points(attribute.get(), file) != 1) {
        throw RunFileError("run file '" + file.string() + "': attribute '" + name + "' of " +
                           object_path(object) + " is not a string");
    }
    if (H5Tis_variable_str(stored.get()) > 0) {
        const Handle type = string_type(file);
        char* data = nullptr;
        check_status(H5Aread(attribute.get(), type.get(), &data), file, what);
        std::string value = data != nullptr ? std::string(data) : std::string();
        H5free_memory(data);
        return value;
    }
    // Fixed-length strings, as other tools may write them.
    const std::size_t size = H5Tget_size(stored.get());
    Handle type(check(H5Tcopy(H5T_C_S1), file, what), H5Tclose);
    check_status(H5Tset_size(type.get(), size), file, what);
    std::string value(size, '\0');
    check_status(H5Aread(attribute.get(), type.get(), value.data()), file, what);
    value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
    return value;
}

double read_double_attribute(hid_t object, const char* name, const std::filesystem::path& file) {
    return read_scalar_attribute<double>(object, name, H5T_NATIVE_DOUBLE, file);
}

std::int64_t read_integer_attribute(hid_t object, const char* name,
                                    const std::filesystem::path& file) {
    return read_scalar_attribute<std::int64_t>(object, name, H5T_NATIVE_INT64, file);
}

std::uint64_t read_unsigned_attribute(hid_t object, const char* name,
                                      const std::filesystem::path& file) {
    return read_scalar_attribute<std::uint64_t>(object, name, H5T_NATIVE_UINT64, file);
}

std::vector<double> read_double_array_attribute(hid_t object, const char* name,
                                                const std::filesystem::path& file) {
    return read_array_attribute<double>(object, name, H5T_NATIVE_DOUBLE, file);
}

std::vector<std::int32_t> read_integer_array_attribute(hid_t object, const char* name,
                                                       const std::filesystem::path& file) {
    return read_array_attribute<std::int32_t>(object, name, H5T_NATIVE_INT32, file);
}

std::vector<std::string> read_string_array_attribute(hid_t object, const char* name,
                                                     const std::filesystem::path& file) {
    Handle attribute = open_attribute(object, name, file);
    const std::string what = "read attribute '" + std::string(name) + "'";
    Handle stored(check(H5Aget_type(attribute.get()), file, what), H5Tclose);
    if (H5Tget_class(stored.get()) != H5T_STRING || H5Tis_variable_str(stored.get()) <= 0) {
        throw RunFileError("run file '" + file.string() + "': attribute '" + name + "' of " +
                           object_path(object) + " is not an array of variable-length strings");
    }
    std::vector<char*> data(static_cast<std::size_t>(attribute_points(attribute.get(), file)));
    std::vector<std::string> values;
    if (data.empty()) {
        return values;
    }
    const Handle type = string_type(file);
    check_status(H5Aread(attribute.get(), type.get(), data.data()), file, what);
    for (char* value : data) {
        values.emplace_back(value != nullptr ? value : "");
        H5free_memory(value);
    }
    return values;
}

void write_dataset(hid_t parent, const char* name, hid_t type, std::size_t rows,
                   std::size_t columns, const void* data, hid_t dataset_creation,
                   const std::filesystem::path& file) {
    const std::array<hsize_t, 2> dims{rows, columns};
    const Handle space = simple_space(std::span(dims.data(), columns == 0 ? 1 : 2), file);
    const std::string what = "write dataset " + child_path(parent, name);
    Handle dataset(check(H5Dcreate2(parent, name, type, space.get(), H5P_DEFAULT, dataset_creation,
                                    H5P_DEFAULT),
                         file, what),
                   H5Dclose);
    if (rows > 0) {
        check_status(H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file,
                     what);
    }
    check_status(dataset.close(), file, what);
}

std::vector<hsize_t> dataset_shape(hid_t parent, const char* name,
                                   const std::filesystem::path& file) {
    const std::string what = "open dataset " + child_path(parent, name);
    Handle dataset(check(H5Dopen2(parent, name, H5P_DEFAULT), file, what), H5Dclose);
    Handle space(check(H5Dget_space(dataset.get()), file, what), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) {
        fail(file, what);
    }
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return dims;
}

void read_dataset(hid_t parent, const char* name, hid_t type, std::size_t rows, std::size_t columns,
                  void* out, const std::filesystem::path& file) {
    const std::string what = "read dataset " + child_path(parent, name);
    if (!link_exists(parent, name)) {
        throw RunFileError("run file '" + file.string() + "': dataset " + child_path(parent, name) +
                           " is missing");
    }
    Handle dataset(check(H5Dopen2(parent, name, H5P_DEFAULT), file, what), H5Dclose);
    Handle space(check(H5Dget_space(dataset.get()), file, what), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::array<hsize_t, 2> dims{};
    const std::array<hsize_t, 2> expected{rows, columns};
    const int expected_rank = columns == 0 ? 1 : 2;
    if (rank == expected_rank) {
        H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    }
    if (rank != expected_rank || dims[0] != expected[0] ||
        (expected_rank == 2 && dims[1] != expected[1])) {
        std::vector<hsize_t> found(rank > 0 ? static_cast<std::size_t>(rank) : 0);
        if (!found.empty()) {
            H5Sget_simple_extent_dims(space.get(), found.data(), nullptr);
        }
        throw RunFileError("run file '" + file.string() + "': dataset " + child_path(parent, name) +
                           " has shape " + shape_text(found) + ", expected " +
                           shape_text(std::span(expected.data(), std::size_t(expected_rank))));
    }
    if (rows > 0) {
        check_status(H5Dread(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), file, what);
    }
}

std::vector<double> read_series_prefix(hid_t dataset, std::size_t rows,
                                       const std::filesystem::path& file) {
    std::vector<double> values(rows);
    if (rows == 0) {
        return values;
    }
    const std::string what = "read series " + object_path(dataset);
    Handle space(check(H5Dget_space(dataset), file, what), H5Sclose);
    const std::array<hsize_t, 1> start{0};
    const std::array<hsize_t, 1> count{rows};
    check_status(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                     count.data(), nullptr),
                 file, what);
    const Handle memory = simple_space(count, file);
    check_status(
        H5Dread(dataset, H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, values.data()),
        file, what);
    return values;
}

} // namespace grains::hdf5
