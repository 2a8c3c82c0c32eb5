#pragma once
// An allocator of cache-line aligned arrays, for ed's hot arrays: a grain's flight record
// (64 B in 3D) and the children of an event-heap node (4 × 16 B) each fill one cache line only if
// the array starts on a line.
#include <cstddef>
#include <new>

namespace grains::ed {

inline constexpr std::size_t cache_line = 64;

template <class T>
struct CacheAligned {
    using value_type = T;

    CacheAligned() = default;
    template <class U>
    constexpr CacheAligned(const CacheAligned<U>&) noexcept {}

    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{cache_line}));
    }
    // The unsized aligned delete: the sized one needs -fsized-deallocation under clang.
    void deallocate(T* p, std::size_t) noexcept {
        ::operator delete (p, std::align_val_t{cache_line});
    }

    template <class U>
    bool operator==(const CacheAligned<U>&) const noexcept {
        return true;
    }
};

} // namespace grains::ed
