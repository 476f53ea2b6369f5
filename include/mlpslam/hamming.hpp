#pragma once
/// @file hamming.hpp
/// Hamming distances of 256-bit ORB descriptors: one pair, and one descriptor against a block,
/// with a POPCNT kernel picked at run time. Core (no OpenCV): the example frontend's matchers and
/// the local map's projection search both use it.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mlpslam::detail {

/// Hamming distance of two 32-byte ORB descriptors.
[[nodiscard]] inline int hamming256(const std::uint8_t* a, const std::uint8_t* b) noexcept {
    int d = 0;
    for (int i = 0; i < 32; i += 8) {
        std::uint64_t x, y;
        std::memcpy(&x, a + i, 8);
        std::memcpy(&y, b + i, 8);
        d += std::popcount(x ^ y);
    }
    return d;
}

/// Hamming distances of one 32-byte descriptor to `n` descriptors `step` bytes apart.
inline void hamming256_row_portable(const std::uint8_t* query, const std::uint8_t* base, std::size_t step, int n,
                                    int* out) noexcept {
    for (int j = 0; j < n; ++j) out[j] = hamming256(query, base + static_cast<std::size_t>(j) * step);
}

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
/// hamming256_row_portable compiled for the POPCNT instruction (about 4x faster); called only
/// when the CPU has it.
__attribute__((target("popcnt"))) inline void hamming256_row_popcnt(const std::uint8_t* query, const std::uint8_t* base,
                                                                    std::size_t step, int n, int* out) noexcept {
    std::uint64_t q[4];
    std::memcpy(q, query, 32);
    for (int j = 0; j < n; ++j) {
        std::uint64_t x[4];
        std::memcpy(x, base + static_cast<std::size_t>(j) * step, 32);
        out[j] = __builtin_popcountll(q[0] ^ x[0]) + __builtin_popcountll(q[1] ^ x[1]) +
                 __builtin_popcountll(q[2] ^ x[2]) + __builtin_popcountll(q[3] ^ x[3]);
    }
}
#endif

/// Hamming distances of one descriptor to a block of descriptors; picks the POPCNT kernel at run
/// time when the CPU has it (a per-call dispatch, no build flag needed).
inline void hamming256_row(const std::uint8_t* query, const std::uint8_t* base, std::size_t step, int n, int* out) noexcept {
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
    static const bool has_popcnt = __builtin_cpu_supports("popcnt");
    if (has_popcnt) {
        hamming256_row_popcnt(query, base, step, n, out);
        return;
    }
#endif
    hamming256_row_portable(query, base, step, n, out);
}

}  // namespace mlpslam::detail
