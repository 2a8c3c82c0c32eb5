#include "core/xdmf.hpp"

#include "core/hdf5_file.hpp"
#include "core/run_layout.hpp"
#include "core/run_reader.hpp"
#include "core/xml_text.hpp"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

namespace grains {

namespace {

// How an array is stored: doubles (the state) or unsigned 4-byte integers (the counters).
constexpr const char* doubles = "NumberType=\"Float\" Precision=\"8\"";
constexpr const char* counters = "NumberType=\"UInt\" Precision=\"4\"";

// <DataItem> referencing an HDF5 dataset with the given dimensions.
void data_item(std::string& out, const std::string& dims, const std::string& file,
               const std::string& dataset, const char* number = doubles) {
    out += "<DataItem Dimensions=\"" + dims + "\" " + number + " Format=\"HDF\">" + file + ":" +
           dataset + "</DataItem>";
}

void attribute(std::string& out, std::string_view name, const char* type, const std::string& dims,
               const std::string& file, const std::string& dataset, const char* number = doubles) {
    out += "        <Attribute Name=\"";
    out += name;
    out += "\" AttributeType=\"";
    out += type;
    out += "\" Center=\"Node\">\n          ";
    data_item(out, dims, file, dataset, number);
    out += "\n        </Attribute>\n";
}

std::string time_text(double t) {
    std::array<char, 32> text{};
    std::snprintf(text.data(), text.size(), "%.17g", t);
    return text.data();
}

[[noreturn]] void fail_io(const std::filesystem::path& path, const char* what) {
    throw RunFileError("sidecar '" + path.string() + "': cannot " + what + ": " +
                       std::strerror(errno));
}

} // namespace

std::filesystem::path xdmf_sidecar_path(const std::filesystem::path& run_file) {
    std::filesystem::path sidecar = run_file;
    sidecar.replace_extension(".xdmf");
    return sidecar;
}

std::string xdmf_document(int dimension, std::size_t grains, std::string_view run_file_name,
                          std::span<const double> frame_times,
                          std::span<const std::vector<std::string>> frame_counters) {
    const std::string file = xml_escaped(run_file_name);
    const std::string n = std::to_string(grains);
    const std::string vector_dims = n + (dimension == 2 ? " 2" : " 3");
    const std::string spin_dims = n + (dimension == 2 ? " 1" : " 3");
    const char* spin_type = dimension == 2 ? "Scalar" : "Vector";
    std::string out;
    out.reserve(256 + frame_times.size() * 1024);
    out += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
    out += "<Xdmf Version=\"2.0\">\n  <Domain>\n";
    out += "    <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < frame_times.size(); ++k) {
        const std::string name = frame_group_name(k);
        const std::string frame = "/frames/" + name;
        out += "      <Grid Name=\"";
        out += name;
        out += "\" GridType=\"Uniform\">\n";
        out += "        <Time Value=\"" + time_text(frame_times[k]) + "\"/>\n";
        out += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n +
               "\" NodesPerElement=\"1\"/>\n";
        out += dimension == 2 ? "        <Geometry GeometryType=\"XY\">\n          "
                              : "        <Geometry GeometryType=\"XYZ\">\n          ";
        data_item(out, vector_dims, file, frame + "/position");
        out += "\n        </Geometry>\n";
        attribute(out, "diameter", "Scalar", n, file, "/grains/diameter");
        attribute(out, "velocity", "Vector", vector_dims, file, frame + "/velocity");
        attribute(out, "angular_velocity", spin_type, spin_dims, file, frame + "/angular_velocity");
        if (k < frame_counters.size()) {
            for (const std::string& counter : frame_counters[k]) {
                const std::string escaped = xml_escaped(counter);
                attribute(out, escaped, "Scalar", n, file, frame + "/" + escaped, counters);
            }
        }
        out += "      </Grid>\n";
    }
    out += "    </Grid>\n  </Domain>\n</Xdmf>\n";
    return out;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
    std::filesystem::path temporary = path;
    temporary += ".tmp";
    const int descriptor = open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (descriptor < 0) {
        fail_io(temporary, "create");
    }
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = write(descriptor, text.data() + done, text.size() - done);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            const int saved = errno;
            close(descriptor);
            errno = saved;
            fail_io(temporary, "write");
        }
        done += static_cast<std::size_t>(n);
    }
    if (close(descriptor) != 0) {
        fail_io(temporary, "close");
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        fail_io(path, "rename the temporary file onto");
    }
}

bool write_xdmf_sidecar(const std::filesystem::path& run_file) {
    const RunReader run(run_file);
    if (!xdmf_sidecar_useful(run.grain_count(), run.frame_count())) {
        std::error_code ignored;
        std::filesystem::remove(xdmf_sidecar_path(run_file), ignored);
        return false;
    }
    std::vector<double> times(run.frame_count());
    std::vector<std::vector<std::string>> frame_counters(run.frame_count());
    for (std::size_t k = 0; k < times.size(); ++k) {
        times[k] = run.frame_time(k);
        frame_counters[k] = run.grain_count_names(k);
    }
    write_file_atomically(xdmf_sidecar_path(run_file),
                          xdmf_document(run.dimension(), run.grain_count(),
                                        run_file.filename().string(), times, frame_counters));
    return true;
}

} // namespace grains
