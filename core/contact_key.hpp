#pragma once
// The identity of a contact, kept from one contact detection to the next so that tangential
// history and warm starts survive: the pair of bodies and the periodic image used.
//
//   i      a grain index;
//   j      a body index (core/index.hpp): a grain j > i, or wall w numbered n + w;
//   image  the wrap-invariant periodic image s' = s + n_i − n_j of body j seen from grain i
//          (core/boundary.hpp), zero for walls, on non-periodic axes and past dimension D.
//
// Keys order lexicographically (i, j, image); contact lists are kept sorted in that order, so
// that matching two consecutive lists is a linear merge, with no hashing.
#include <array>
#include <compare>
#include <cstdint>

namespace grains {

struct ContactKey {
    std::uint32_t i = 0;
    std::uint32_t j = 0;
    std::array<std::int32_t, 3> image{};

    constexpr auto operator<=>(const ContactKey&) const = default;
};

static_assert(sizeof(ContactKey) == 20, "ContactKey is stored by the million: keep it packed");

} // namespace grains
