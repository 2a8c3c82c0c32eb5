#pragma once
// The XDMF sidecar of a run file: RUN.xdmf beside RUN.h5, an XML description of the HDF5
// datasets that lets ParaView (and VisIt) open the run as a time series of point clouds. It
// holds no data; every array is a reference "RUN.h5:/frames/NNNNNN/position".
//
//   Domain
//     Grid "grains"  temporal collection, one uniform grid per frame:
//       Time       the frame's time attribute
//       Topology   Polyvertex, one vertex per grain
//       Geometry   XY (2D) or XYZ (3D) from /frames/NNNNNN/position
//       Attribute  diameter          Scalar  /grains/diameter (static, shared by every frame)
//                  velocity          Vector  /frames/NNNNNN/velocity
//                  angular_velocity  Scalar in 2D (n × 1), Vector in 3D (n × 3)
//                  the method's per-grain counters of the frame (ed: collisions), Scalar (n),
//                  unsigned 4-byte integers
//
// 2D vectors are referenced as they are stored, n × 2. ParaView's "XDMF Reader" (Xdmf2) pads
// them with a zero third component, so Glyph and Warp By Vector work; its "Xdmf3 Reader S/T"
// give a 2-component array. An XDMF Function JOIN($0, $1, 0 * $0) over HyperSlab columns
// would pad them explicitly, but ParaView 5.11's Xdmf3 readers drop every Function and
// HyperSlab attribute (and read JOIN as a concatenation, not an interleave), losing the
// velocity altogether; plain references are read correctly by every reader
// (docs/output.md records the check).
//
// The sidecar is replaced atomically (written to RUN.xdmf.tmp, then renamed), so a reader
// never sees a half-written sidecar, and it only lists frames already committed to RUN.h5.
// It exists once the run has a frame and a grain: ParaView 5.11's XDMF reader crashes on a
// temporal collection without grids and fails on grids without points.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace grains {

// RUN.xdmf for RUN.h5 (the extension replaced).
std::filesystem::path xdmf_sidecar_path(const std::filesystem::path& run_file);

// Whether a run of `grains` grains and `frames` frames gets a sidecar (see above).
inline bool xdmf_sidecar_useful(std::size_t grains, std::size_t frames) {
    return grains > 0 && frames > 0;
}

// The XDMF text for a run of `grains` grains in `dimension` D whose frames k = 0… have the
// given times and per-grain counters (frame_counters[k], empty for none; or no entry at all);
// `run_file_name` is the HDF5 file's name as seen from the sidecar's folder.
std::string xdmf_document(int dimension, std::size_t grains, std::string_view run_file_name,
                          std::span<const double> frame_times,
                          std::span<const std::vector<std::string>> frame_counters = {});

// Writes `text` to `path` through a temporary file and a rename. Throws RunFileError.
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

// Rewrites the sidecar of an existing run file from the file itself (for instance after a run
// was killed between two sidecar updates); removes it when the run gets none. Returns whether
// a sidecar was written.
bool write_xdmf_sidecar(const std::filesystem::path& run_file);

} // namespace grains
