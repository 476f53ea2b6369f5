#pragma once
/// @file aligned.hpp
/// Cache-line aligned storage for SIMD workspaces and structure-of-arrays batches.

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

namespace mlpslam {

/// Alignment of every SIMD workspace: one cache line, enough for AVX-512 loads.
inline constexpr std::size_t kSimdAlignment = 64;

/// Allocator returning memory aligned to `Alignment` bytes.
template <class T, std::size_t Alignment = kSimdAlignment>
struct AlignedAllocator {
    using value_type = T;
    template <class U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment>;
    };

    AlignedAllocator() noexcept = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U, Alignment>&) noexcept {}

    [[nodiscard]] T* allocate(std::size_t n) {
        if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{Alignment}));
    }
    void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{Alignment}); }

    template <class U>
    bool operator==(const AlignedAllocator<U, Alignment>&) const noexcept {
        return true;
    }
};

/// std::vector whose data() is 64-byte aligned.
template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

/// Rounds `n` up to a multiple of `m` (m > 0).
[[nodiscard]] constexpr std::size_t round_up(std::size_t n, std::size_t m) noexcept { return (n + m - 1) / m * m; }

}  // namespace mlpslam
