#pragma once
/// @file mlp/kernels_avx2.hpp
/// AVX2+FMA kernel: 8 points per ymm, tiles of kTile points carried through every layer in an
/// L1-resident workspace, each layer register-blocked over kBlock output neurons (kBlock x
/// kMaxVectors accumulators of the 16 ymm registers). Compiled through a function target
/// attribute; call it only where __builtin_cpu_supports("avx2") and ("fma") hold.

#include <mlpslam/mlp/kernels_scalar.hpp>
#include <mlpslam/mlp/packed.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <utility>

#define MLPSLAM_DETAIL_TARGET_AVX2 __attribute__((target("avx2,fma")))

namespace mlpslam::detail::avx2 {

inline constexpr std::size_t kLanes = 8;        ///< floats per ymm
inline constexpr int kBlock = 4;                ///< R: output neurons per register block
inline constexpr int kMaxVectors = 3;           ///< ymm per neuron in a full tile
inline constexpr std::size_t kTile = kLanes * kMaxVectors;  ///< points per full tile

/// Floats of workspace the kernel needs for a model whose widest layer is `max_width`.
[[nodiscard]] constexpr std::size_t workspace_floats(std::size_t max_width) noexcept { return 2 * max_width * kTile; }

/// log1p(max(x, 0)) per lane; the same algorithm as avx512::log1p_ps.
MLPSLAM_DETAIL_TARGET_AVX2 inline __m256 log1p_ps(__m256 x) noexcept {
    const __m256 one = _mm256_set1_ps(1.0f);
    x = _mm256_max_ps(x, _mm256_setzero_ps());  // NaN -> 0, as scale_feature
    const __m256 u = _mm256_add_ps(one, x);
    const __m256 c = _mm256_div_ps(_mm256_sub_ps(x, _mm256_sub_ps(u, one)), u);
    const __m256i bits = _mm256_castps_si256(u);
    const __m256i ei = _mm256_srai_epi32(_mm256_sub_epi32(bits, _mm256_set1_epi32(0x3f3504f3)), 23);
    const __m256 m = _mm256_castsi256_ps(_mm256_sub_epi32(bits, _mm256_slli_epi32(ei, 23)));
    const __m256 f = _mm256_sub_ps(m, one);
    const __m256 e = _mm256_cvtepi32_ps(ei);
    const __m256 z = _mm256_mul_ps(f, f);
    __m256 y = _mm256_set1_ps(7.0376836292e-2f);
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(-1.1514610310e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(1.1676998740e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(-1.2420140846e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(1.4249322787e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(-1.6668057665e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(2.0000714765e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(-2.4999993993e-1f));
    y = _mm256_fmadd_ps(y, f, _mm256_set1_ps(3.3333331174e-1f));
    y = _mm256_mul_ps(_mm256_mul_ps(y, f), z);
    y = _mm256_fmadd_ps(e, _mm256_set1_ps(-2.12194440e-4f), y);
    y = _mm256_fmadd_ps(z, _mm256_set1_ps(-0.5f), y);
    __m256 r = _mm256_add_ps(f, y);
    r = _mm256_fmadd_ps(e, _mm256_set1_ps(0.693359375f), r);
    r = _mm256_add_ps(r, c);
    const __m256 inf = _mm256_set1_ps(__builtin_inff());
    return _mm256_blendv_ps(r, inf, _mm256_cmp_ps(x, inf, _CMP_EQ_OQ));
}

/// R output neurons x NV ymm of points: acc = b + sum_k w_k x_k, ReLU, store; split k into S
/// partial sums when there are fewer than 8 accumulators.
template <int R, int NV>
MLPSLAM_DETAIL_TARGET_AVX2 inline void dense_block(const float* __restrict w, const float* __restrict b,
                                                   const float* __restrict in, std::size_t inputs,
                                                   float* __restrict out, bool relu) noexcept {
    constexpr int S = (R * NV >= 8) ? 1 : (R * NV >= 4 ? 2 : 4);
    __m256 acc[S][R][NV];
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
        const __m256 bias = _mm256_set1_ps(b[r]);
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            acc[0][r][v] = bias;
#pragma GCC unroll 16
            for (int s = 1; s < S; ++s) acc[s][r][v] = _mm256_setzero_ps();
        }
    }
    std::size_t k = 0;
    for (; k + S <= inputs; k += S) {
#pragma GCC unroll 16
        for (int s = 0; s < S; ++s) {
            __m256 xv[NV];
#pragma GCC unroll 16
            for (int v = 0; v < NV; ++v) xv[v] = _mm256_load_ps(in + (k + s) * kTile + v * kLanes);
#pragma GCC unroll 16
            for (int r = 0; r < R; ++r) {
                const __m256 wv = _mm256_broadcast_ss(w + (k + s) * R + r);
#pragma GCC unroll 16
                for (int v = 0; v < NV; ++v) acc[s][r][v] = _mm256_fmadd_ps(wv, xv[v], acc[s][r][v]);
            }
        }
    }
    for (; k < inputs; ++k) {
        __m256 xv[NV];
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) xv[v] = _mm256_load_ps(in + k * kTile + v * kLanes);
#pragma GCC unroll 16
        for (int r = 0; r < R; ++r) {
            const __m256 wv = _mm256_broadcast_ss(w + k * R + r);
#pragma GCC unroll 16
            for (int v = 0; v < NV; ++v) acc[0][r][v] = _mm256_fmadd_ps(wv, xv[v], acc[0][r][v]);
        }
    }
    const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            __m256 a = acc[0][r][v];
#pragma GCC unroll 16
            for (int s = 1; s < S; ++s) a = _mm256_add_ps(a, acc[s][r][v]);
            if (relu) a = _mm256_max_ps(a, zero);
            _mm256_store_ps(out + r * kTile + v * kLanes, a);
        }
    }
}

/// The last outputs % kBlock neurons of a layer.
template <int NV, int... Rs>
MLPSLAM_DETAIL_TARGET_AVX2 inline void dense_remainder(std::size_t rem, const float* w, const float* b, const float* in,
                                                       std::size_t inputs, float* out, bool relu,
                                                       std::integer_sequence<int, Rs...>) noexcept {
    ((rem == static_cast<std::size_t>(Rs + 1) ? dense_block<Rs + 1, NV>(w, b, in, inputs, out, relu) : void()), ...);
}

/// One layer on a tile: rows of `in` (inputs x kTile) to rows of `out` (outputs x kTile).
template <int NV>
MLPSLAM_DETAIL_TARGET_AVX2 inline void dense_layer(const PackedMlp& m, const PackedMlpLayer& layer, const float* in,
                                                   float* out, bool relu) noexcept {
    const float* w = m.weights.data() + layer.weight_offset;
    const float* b = m.bias.data() + layer.bias_offset;
    std::size_t j0 = 0;
    for (; j0 + kBlock <= layer.outputs; j0 += kBlock)
        dense_block<kBlock, NV>(w + j0 * layer.inputs, b + j0, in, layer.inputs, out + j0 * kTile, relu);
    if (j0 < layer.outputs)
        dense_remainder<NV>(layer.outputs - j0, w + j0 * layer.inputs, b + j0, in, layer.inputs, out + j0 * kTile, relu,
                            std::make_integer_sequence<int, kBlock - 1>{});
}

/// Points [i0, i0 + n) with 8 * (NV - 1) < n <= 8 * NV, through every layer.
template <int NV>
MLPSLAM_DETAIL_TARGET_AVX2 inline void forward_tile(const PackedMlp& m, FeatureView x, std::size_t i0, std::size_t n,
                                                    float* workspace, const MlpOutputs& out) noexcept {
    float* a = workspace;
    float* h = workspace + m.max_width * kTile;
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (std::size_t d = 0; d < m.dims; ++d) {
        const float* row = x.data + d * x.stride + i0;
        const bool log1p = (m.log1p_mask >> d) & 1u;
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            const std::size_t left = n - static_cast<std::size_t>(v) * kLanes;
            __m256 xv = left >= kLanes
                            ? _mm256_loadu_ps(row + v * kLanes)
                            : _mm256_maskload_ps(row + v * kLanes,
                                                 _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(left)), lane));
            if (log1p) xv = log1p_ps(xv);
            _mm256_store_ps(a + d * kTile + v * kLanes, xv);
        }
    }
    float* in = a;
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        dense_layer<NV>(m, m.layers[l], in, h, l + 1 < m.layers.size());
        std::swap(in, h);
    }
    write_mlp_tile_outputs(in, in + kTile, i0, n, out);
}

/// Forward pass of a whole batch; `workspace` is 64-byte aligned with workspace_floats(m.max_width) floats.
MLPSLAM_DETAIL_TARGET_AVX2 inline void mlp_forward(const PackedMlp& m, FeatureView x, float* workspace,
                                                   const MlpOutputs& out) noexcept {
    std::size_t i0 = 0;
    for (; i0 + kTile <= x.count; i0 += kTile) forward_tile<kMaxVectors>(m, x, i0, kTile, workspace, out);
    const std::size_t rem = x.count - i0;
    if (rem == 0) return;
    if (rem <= kLanes) forward_tile<1>(m, x, i0, rem, workspace, out);
    else if (rem <= 2 * kLanes) forward_tile<2>(m, x, i0, rem, workspace, out);
    else forward_tile<3>(m, x, i0, rem, workspace, out);
    static_assert(kMaxVectors == 3, "extend the tail dispatch");
}

}  // namespace mlpslam::detail::avx2

#endif
