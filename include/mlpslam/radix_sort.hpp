#pragma once
/// @file radix_sort.hpp
/// radix_sort: a stable LSD radix sort by a 64-bit key, a byte at a time, skipping the bytes in
/// which no two keys differ. For the per-frame sorts of a hot path (stages/dynamic_belief.hpp):
/// linear in the number of elements for the few bytes that small ids occupy, and, with a scratch
/// buffer kept between calls, no allocation once both have grown.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mlpslam {

/// Sorts `v` by key(e) (any callable giving a std::uint64_t), keeping the order of equal keys.
/// `scratch` is a buffer of the same type, kept between calls; on return it holds no element of
/// interest. The two vectors may swap their storage.
template <class T, class Key>
void radix_sort(std::vector<T>& v, std::vector<T>& scratch, Key key) {
    if (v.size() < 2) return;
    const std::uint64_t first = key(v.front());
    std::uint64_t varying = 0;
    for (const T& e : v) varying |= key(e) ^ first;
    scratch.resize(v.size());
    std::array<std::size_t, 257> start{};
    for (int shift = 0; shift < 64; shift += 8) {
        if (((varying >> shift) & 0xffu) == 0) continue;
        start.fill(0);
        for (const T& e : v) ++start[((key(e) >> shift) & 0xffu) + 1];
        for (std::size_t b = 0; b < 256; ++b) start[b + 1] += start[b];
        for (const T& e : v) scratch[start[(key(e) >> shift) & 0xffu]++] = e;
        v.swap(scratch);
    }
}

}  // namespace mlpslam
