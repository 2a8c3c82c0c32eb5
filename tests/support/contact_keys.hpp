#pragma once
// Contact keys written by hand in the tests of the contact network and its measures.
#include "core/contact_network.hpp"

#include <array>
#include <cstdint>

namespace grains::test {

inline ContactKey key(std::uint32_t i, std::uint32_t j, std::array<std::int32_t, 3> image = {}) {
    return ContactKey{i, j, image};
}

} // namespace grains::test
