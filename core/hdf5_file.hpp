#pragma once
// A thin RAII layer over the HDF5 C library, used by the run writer and reader:
//
//   Handle        owns one hid_t and closes it with the function of its kind (H5Fclose,
//                 H5Gclose…), so that an exception thrown half-way through writing a frame leaks
//                 nothing;
//   QuietErrors   while alive, HDF5 does not print its error stack to stderr (the previous
//                 automatic handler is restored afterwards, so a host program that wants HDF5's
//                 printing keeps it outside grains' calls);
//   check()       turns a failed call (negative hid_t or herr_t) into a RunFileError whose
//                 message names the file, what was being done and HDF5's own error stack;
//   attributes and datasets of native types, with the shape checked on reading.
//
// Strings are stored as variable-length UTF-8 strings, which h5py returns as `str` and which
// have no size limit (the scene text can exceed the 64 KiB of an object-header message).
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace grains {

// A run file could not be written or read: the message names the file and what is wrong.
class RunFileError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

namespace hdf5 {

class Handle {
  public:
    using Closer = herr_t (*)(hid_t);

    Handle() = default;
    Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    ~Handle() { reset(); }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) {
        other.id_ = H5I_INVALID_HID;
    }
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = other.id_;
            closer_ = other.closer_;
            other.id_ = H5I_INVALID_HID;
        }
        return *this;
    }

    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }

    // Closes now and reports the status (a destructor cannot); the handle is empty afterwards.
    herr_t close() {
        herr_t status = 0;
        if (id_ >= 0 && closer_ != nullptr) {
            status = closer_(id_);
        }
        id_ = H5I_INVALID_HID;
        return status;
    }
    void reset() { (void)close(); }

  private:
    hid_t id_ = H5I_INVALID_HID;
    Closer closer_ = nullptr;
};

class QuietErrors {
  public:
    QuietErrors();
    ~QuietErrors();
    QuietErrors(const QuietErrors&) = delete;
    QuietErrors& operator=(const QuietErrors&) = delete;

  private:
    H5E_auto2_t saved_function_ = nullptr;
    void* saved_data_ = nullptr;
};

// HDF5's current error stack as one line, innermost cause last; clears the stack.
std::string error_stack();

// Throws RunFileError("run file 'F': <what>: <HDF5 error stack>").
[[noreturn]] void fail(const std::filesystem::path& file, std::string_view what);

inline hid_t check(hid_t id, const std::filesystem::path& file, std::string_view what) {
    if (id < 0) {
        fail(file, what);
    }
    return id;
}
inline void check_status(herr_t status, const std::filesystem::path& file, std::string_view what) {
    if (status < 0) {
        fail(file, what);
    }
}

// Property lists and groups.
Handle property_list(hid_t cls, const std::filesystem::path& file);
Handle create_group(hid_t parent, const char* name, const std::filesystem::path& file);
Handle open_group(hid_t parent, const char* name, const std::filesystem::path& file);
bool link_exists(hid_t parent, const char* name);

// Attributes (scalar or 1-D) on an object.
void write_attribute(hid_t object, const char* name, std::string_view value,
                     const std::filesystem::path& file);
void write_attribute(hid_t object, const char* name, double value,
                     const std::filesystem::path& file);
void write_integer_attribute(hid_t object, const char* name, std::int64_t value,
                             const std::filesystem::path& file);
void write_unsigned_attribute(hid_t object, const char* name, std::uint64_t value,
                              const std::filesystem::path& file);
void write_attribute(hid_t object, const char* name, std::span<const double> values,
                     const std::filesystem::path& file);
void write_attribute(hid_t object, const char* name, std::span<const std::int32_t> values,
                     const std::filesystem::path& file);
void write_attribute(hid_t object, const char* name, std::span<const std::string> values,
                     const std::filesystem::path& file);

bool attribute_exists(hid_t object, const char* name);
std::string read_string_attribute(hid_t object, const char* name,
                                  const std::filesystem::path& file);
double read_double_attribute(hid_t object, const char* name, const std::filesystem::path& file);
std::int64_t read_integer_attribute(hid_t object, const char* name,
                                    const std::filesystem::path& file);
std::uint64_t read_unsigned_attribute(hid_t object, const char* name,
                                      const std::filesystem::path& file);
std::vector<double> read_double_array_attribute(hid_t object, const char* name,
                                                const std::filesystem::path& file);
std::vector<std::int32_t> read_integer_array_attribute(hid_t object, const char* name,
                                                       const std::filesystem::path& file);
std::vector<std::string> read_string_array_attribute(hid_t object, const char* name,
                                                     const std::filesystem::path& file);

// Datasets. `type` is a native memory type (H5T_NATIVE_DOUBLE…), used for the file too: the
// file holds little-endian IEEE doubles and two's-complement integers on every machine grains
// runs on, and readers convert if they must. Frame datasets are contiguous (written once, read
// whole); `columns` = 0 makes a 1-D dataset of `rows` entries, otherwise rows × columns.
void write_dataset(hid_t parent, const char* name, hid_t type, std::size_t rows,
                   std::size_t columns, const void* data, hid_t dataset_creation,
                   const std::filesystem::path& file);

// The shape of a dataset: one entry per dimension.
std::vector<hsize_t> dataset_shape(hid_t parent, const char* name,
                                   const std::filesystem::path& file);

// Reads a whole dataset into `out` (resized by the caller to rows × max(columns, 1) values of
// `type`), after checking that its shape is (rows) when columns = 0, else (rows × columns).
void read_dataset(hid_t parent, const char* name, hid_t type, std::size_t rows, std::size_t columns,
                  void* out, const std::filesystem::path& file);

// The leading rows of a 1-D dataset (a series may hold one row more than the reader uses).
std::vector<double> read_series_prefix(hid_t dataset, std::size_t rows,
                                       const std::filesystem::path& file);

} // namespace hdf5
} // namespace grains
