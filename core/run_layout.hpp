#pragma once
// What the run writer, reader and XDMF sidecar agree on about the file layout
// (docs/output.md): its version and the names of the frame groups.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace grains {

// The version of the layout, stored as the root attribute `layout`; readers refuse files with a
// larger value. Adding datasets or attributes keeps it; changing the meaning or shape of
// existing ones increments it.
inline constexpr std::int64_t run_file_layout = 1;

// Frame k lives in /frames/NNNNNN: six digits, zero padded, more past 999999.
inline std::string frame_group_name(std::size_t k) {
    std::array<char, 24> name{};
    std::snprintf(name.data(), name.size(), "%06zu", k);
    return name.data();
}

} // namespace grains
