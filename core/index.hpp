#pragma once
// Typed indices (Drake's TypeSafeIndex, Box2D's ids): a grain index, a wall index, a body index
// and a contact index are different types, so that mixing them does not compile. Hot loops work
// on the raw std::uint32_t values stored in flat arrays; these types guard the interfaces.
//
// Bodies are numbered as the vertices of the contact graph: grains 0 … n−1, then walls
// n … n + n_walls − 1.
#include <compare>
#include <cstdint>
#include <limits>

namespace grains {

template <class Tag>
struct Index {
    using value_type = std::uint32_t;
    static constexpr value_type invalid_value = std::numeric_limits<value_type>::max();

    value_type value = invalid_value;

    constexpr Index() = default;
    constexpr explicit Index(value_type v) : value(v) {}
    constexpr bool valid() const { return value != invalid_value; }
    constexpr auto operator<=>(const Index&) const = default;
};

using GrainIndex = Index<struct GrainTag>;
using WallIndex = Index<struct WallTag>;
using BodyIndex = Index<struct BodyTag>;
using ContactIndex = Index<struct ContactTag>;

} // namespace grains
