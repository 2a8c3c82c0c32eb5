#include "core/run_reader.hpp"
#include "core/run_writer.hpp"
#include "core/xdmf.hpp"
#include "tests/core/run_file_support.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <fstream>

using namespace grains;
using namespace grains::test;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
        ++n;
    }
    return n;
}

} // namespace

TEST_CASE("the sidecar describes every frame with references into the run file",
          "[core][output][xdmf]") {
    const std::vector<double> times{0.0, 0.25, 1.0 / 3.0};
    const std::string xml3 = xdmf_document(3, 42, "run&1.h5", times);
    CHECK(count(xml3, "GridType=\"Uniform\"") == 3);
    CHECK(count(xml3, "<Time Value=") == 3);
    CHECK(xml3.find("<Time Value=\"0.33333333333333331\"/>") != std::string::npos);
    CHECK(count(xml3, "TopologyType=\"Polyvertex\" NumberOfElements=\"42\"") == 3);
    CHECK(count(xml3, "GeometryType=\"XYZ\"") == 3);
    CHECK(xml3.find("Dimensions=\"42 3\" NumberType=\"Float\" Precision=\"8\" "
                    "Format=\"HDF\">run&amp;1.h5:/frames/000002/position</DataItem>") !=
          std::string::npos);
    CHECK(count(xml3, "run&amp;1.h5:/grains/diameter") == 3);
    CHECK(count(xml3, "Name=\"angular_velocity\" AttributeType=\"Vector\"") == 3);
    CHECK(xml3.substr(xml3.size() - 8) == "</Xdmf>\n");

    const std::string xml2 = xdmf_document(2, 5, "run.h5", times);
    CHECK(count(xml2, "GeometryType=\"XY\"") == 3);
    CHECK(xml2.find("Dimensions=\"5 2\" NumberType=\"Float\" Precision=\"8\" "
                    "Format=\"HDF\">run.h5:/frames/000001/velocity") != std::string::npos);
    CHECK(count(xml2, "Name=\"angular_velocity\" AttributeType=\"Scalar\"") == 3);
    CHECK(xml2.find("Dimensions=\"5 1\" NumberType=\"Float\" Precision=\"8\" "
                    "Format=\"HDF\">run.h5:/frames/000000/angular_velocity") != std::string::npos);

    const std::string empty = xdmf_document(2, 5, "run.h5", {});
    CHECK(count(empty, "<Grid ") == 1);
}

TEST_CASE("every dataset the sidecar references exists with the stated dimensions",
          "[core][output][xdmf]") {
    ScratchFolder folder("sidecar");
    const std::filesystem::path file = folder / "run.h5";
    {
        RunWriter<2> writer(file, run_scene<2>(9, 1, true), "md", run_series_names());
        for (std::size_t k = 0; k < 4; ++k) {
            // A per-grain counter in the last three frames (as ed's collisions).
            FrameGrainCounts counts;
            if (k > 0) {
                counts.push_back({"collisions", std::vector<std::uint32_t>(9, std::uint32_t(k))});
            }
            writer.write_frame(run_state<2>(9, 1, k), run_contacts<2>(9, 1, k, true), counts);
            writer.append_series(run_series_time(k), run_series_values(k));
        }
        writer.finish("completed");
    }
    const std::string xml = read_text(xdmf_sidecar_path(file));
    CHECK_FALSE(std::filesystem::exists(folder / "run.xdmf.tmp"));
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    // Each reference reads <DataItem Dimensions="D" … Format="HDF">run.h5:/path</DataItem>.
    const std::string format = "Format=\"HDF\">run.h5:";
    std::size_t items = 0;
    for (std::size_t at = xml.find(format); at != std::string::npos;
         at = xml.find(format, at + 1)) {
        ++items;
        const std::size_t path_begin = at + format.size();
        const std::string path = xml.substr(path_begin, xml.find('<', path_begin) - path_begin);
        const std::size_t dims_begin = xml.rfind("Dimensions=\"", at) + 12;
        const std::string dims = xml.substr(dims_begin, xml.find('"', dims_begin) - dims_begin);
        INFO(path);
        const hid_t dataset = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
        REQUIRE(dataset >= 0);
        const hid_t space = H5Dget_space(dataset);
        std::array<hsize_t, 2> shape{};
        const int rank = H5Sget_simple_extent_ndims(space);
        H5Sget_simple_extent_dims(space, shape.data(), nullptr);
        std::string stated = std::to_string(shape[0]);
        if (rank == 2) {
            stated += " " + std::to_string(shape[1]);
        }
        CHECK(stated == dims);
        H5Sclose(space);
        H5Dclose(dataset);
    }
    H5Fclose(f);
    // position, diameter, velocity, angular_velocity per frame, collisions in three
    CHECK(items == 4 * 4 + 3);
    CHECK(count(xml, "Name=\"collisions\" AttributeType=\"Scalar\"") == 3);
    CHECK(count(xml, "Dimensions=\"9\" NumberType=\"UInt\" Precision=\"4\"") == 3);
    CHECK(RunReader(file).grain_count_names(0).empty());
    CHECK(RunReader(file).grain_count_names(3) == std::vector<std::string>{"collisions"});

    // The sidecar can be rebuilt from the run file alone, identically.
    std::filesystem::remove(xdmf_sidecar_path(file));
    CHECK(write_xdmf_sidecar(file));
    CHECK(read_text(xdmf_sidecar_path(file)) == xml);
}

TEST_CASE("a run without frames or grains has no sidecar", "[core][output][xdmf]") {
    // ParaView 5.11's XDMF reader crashes on an empty temporal collection.
    ScratchFolder folder("no_sidecar");
    const std::filesystem::path file = folder / "run.h5";
    std::ofstream(xdmf_sidecar_path(file)) << "stale sidecar of an earlier run";
    {
        RunWriter<2> writer(file, run_scene<2>(4, 0, false), "md", {});
        CHECK_FALSE(std::filesystem::exists(xdmf_sidecar_path(file)));
        writer.finish("completed");
    }
    CHECK_FALSE(std::filesystem::exists(xdmf_sidecar_path(file)));
    CHECK_FALSE(write_xdmf_sidecar(file));
    {
        RunWriter<3> writer(file, run_scene<3>(0, 0, false), "md", {});
        writer.write_frame(run_state<3>(0, 0, 0), FrameContacts<3>{});
        writer.finish("completed");
    }
    CHECK_FALSE(std::filesystem::exists(xdmf_sidecar_path(file)));
}

TEST_CASE("the sidecar lags a long run by at most 1/64 of its frames", "[core][output][xdmf]") {
    ScratchFolder folder("lag");
    const std::filesystem::path file = folder / "run.h5";
    RunWriter<3> writer(file, run_scene<3>(1, 0, false), "ed", {});
    std::size_t entries_written = 0; // grid entries written over all rewrites
    std::string previous;
    for (std::size_t k = 0; k < 400; ++k) {
        writer.write_frame(run_state<3>(1, 0, k), FrameContacts<3>{});
        const std::string xml = read_text(xdmf_sidecar_path(file));
        const std::size_t listed = count(xml, "GridType=\"Uniform\"");
        const std::size_t written = k + 1;
        CHECK(listed <= written);
        CHECK(written - listed <= std::max<std::size_t>(1, written / 64));
        if (written <= 64) {
            CHECK(listed == written);
        }
        entries_written += xml != previous ? listed : 0;
        previous = xml;
    }
    // Rewriting at every frame would write 400 · 401 / 2 = 80200 entries; the lag bounds the
    // amortized cost to about 64 entries a frame past the first 128 frames.
    CHECK(entries_written < 128 * 129 / 2 + 2 * 64 * (400 - 128));
    writer.finish("completed");
    CHECK(count(read_text(xdmf_sidecar_path(file)), "GridType=\"Uniform\"") == 400);
}
