#pragma once
/// @file mlp/kernels_avx512.hpp
/// AVX-512F kernel: 16 points per zmm lane set, tiles of kTile points carried through every layer
/// in an L1-resident workspace, each layer register-blocked over kBlock output neurons, the last
/// hidden layer fused with the output layer; batches under kSmallBatch points put neurons in the
/// lanes instead (forward_point).
/// Compiled through a function target attribute, so it needs no -m flag from the consumer; call it
/// only where __builtin_cpu_supports("avx512f") holds (MlpClassifier does that).

#include <mlpslam/mlp/kernels_scalar.hpp>
#include <mlpslam/mlp/packed.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <utility>

#define MLPSLAM_DETAIL_TARGET_AVX512 __attribute__((target("avx512f,avx512dq,avx512bw,avx512vl,fma")))

// GCC 12 reports the "__Y = __Y" of _mm512_undefined_ps inside many intrinsics as maybe-uninitialized
// (GCC bug 105593, fixed in 13); the warning is spurious.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace mlpslam::detail::avx512 {

inline constexpr std::size_t kLanes = 16;       ///< floats per zmm
inline constexpr int kBlock = 8;                ///< R: output neurons per register block
inline constexpr int kMaxVectors = 2;           ///< zmm per neuron in a full tile
inline constexpr std::size_t kTile = kLanes * kMaxVectors;  ///< points per full tile

/// Floats of workspace the kernel needs for a model whose widest layer is `max_width`.
[[nodiscard]] constexpr std::size_t workspace_floats(std::size_t max_width) noexcept { return 2 * max_width * kTile; }

/// log1p(max(x, 0)) per lane: log(u) for u = 1 + x by exponent split and the Cephes logf
/// polynomial on [sqrt(1/2), sqrt(2)), plus the rounding correction (x - (u - 1)) / u.
/// Relative error about 2e-7 (measured against std::log1p in the tests' comparisons).
MLPSLAM_DETAIL_TARGET_AVX512 inline __m512 log1p_ps(__m512 x) noexcept {
    const __m512 one = _mm512_set1_ps(1.0f);
    x = _mm512_max_ps(x, _mm512_setzero_ps());  // NaN -> 0, as scale_feature
    const __m512 u = _mm512_add_ps(one, x);
    const __m512 c = _mm512_div_ps(_mm512_sub_ps(x, _mm512_sub_ps(u, one)), u);
    const __m512i bits = _mm512_castps_si512(u);
    const __m512i ei = _mm512_srai_epi32(_mm512_sub_epi32(bits, _mm512_set1_epi32(0x3f3504f3)), 23);
    const __m512 m = _mm512_castsi512_ps(_mm512_sub_epi32(bits, _mm512_slli_epi32(ei, 23)));
    const __m512 f = _mm512_sub_ps(m, one);
    const __m512 e = _mm512_cvtepi32_ps(ei);
    const __m512 z = _mm512_mul_ps(f, f);
    __m512 y = _mm512_set1_ps(7.0376836292e-2f);
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(-1.1514610310e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(1.1676998740e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(-1.2420140846e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(1.4249322787e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(-1.6668057665e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(2.0000714765e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(-2.4999993993e-1f));
    y = _mm512_fmadd_ps(y, f, _mm512_set1_ps(3.3333331174e-1f));
    y = _mm512_mul_ps(_mm512_mul_ps(y, f), z);
    y = _mm512_fmadd_ps(e, _mm512_set1_ps(-2.12194440e-4f), y);
    y = _mm512_fmadd_ps(z, _mm512_set1_ps(-0.5f), y);
    __m512 r = _mm512_add_ps(f, y);
    r = _mm512_fmadd_ps(e, _mm512_set1_ps(0.693359375f), r);
    r = _mm512_add_ps(r, c);
    const __m512 inf = _mm512_set1_ps(__builtin_inff());
    return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(x, inf, _CMP_EQ_OQ), r, inf);
}

/// Stores a block's activations into the next layer's input rows.
struct StoreRows {
    float* out;
    MLPSLAM_DETAIL_TARGET_AVX512 void operator()(int r, int v, __m512 a) const noexcept {
        _mm512_store_ps(out + r * kTile + v * kLanes, a);
    }
};

/// Feeds a block of the last hidden layer straight into the two logits (the output layer fused
/// into it): acc[c] += W_out(c, j0 + r) * h_r, in two interleaved sets (even and odd r) to halve
/// the dependency chains. The hidden activations never leave the registers.
template <int NV>
struct AccumulateLogits {
    const float* w_out;  ///< packed output layer: W_out(c, j) at w_out[j * 2 + c]
    std::size_t j0;
    __m512 (*acc)[2][NV];  ///< [set][class][vector]
    MLPSLAM_DETAIL_TARGET_AVX512 void operator()(int r, int v, __m512 a) const noexcept {
        const std::size_t j = j0 + static_cast<std::size_t>(r);
        auto& set = acc[r & 1];
        set[0][v] = _mm512_fmadd_ps(_mm512_set1_ps(w_out[j * 2]), a, set[0][v]);
        set[1][v] = _mm512_fmadd_ps(_mm512_set1_ps(w_out[j * 2 + 1]), a, set[1][v]);
    }
};

/// R output neurons x NV zmm of points: acc = b + sum_k w_k x_k, ReLU, then sink(r, v, acc).
/// With fewer than 8 accumulators the k loop is split into S interleaved partial sums to hide the
/// FMA latency.
template <int R, int NV, class Sink>
MLPSLAM_DETAIL_TARGET_AVX512 inline void dense_block(const float* __restrict w, const float* __restrict b,
                                                     const float* __restrict in, std::size_t inputs, bool relu,
                                                     const Sink& sink) noexcept {
    constexpr int S = (R * NV >= 8) ? 1 : (R * NV >= 4 ? 2 : 4);
    __m512 acc[S][R][NV];
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
        const __m512 bias = _mm512_set1_ps(b[r]);
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            acc[0][r][v] = bias;
#pragma GCC unroll 16
            for (int s = 1; s < S; ++s) acc[s][r][v] = _mm512_setzero_ps();
        }
    }
    std::size_t k = 0;
    for (; k + S <= inputs; k += S) {
#pragma GCC unroll 16
        for (int s = 0; s < S; ++s) {
            __m512 xv[NV];
#pragma GCC unroll 16
            for (int v = 0; v < NV; ++v) xv[v] = _mm512_load_ps(in + (k + s) * kTile + v * kLanes);
#pragma GCC unroll 16
            for (int r = 0; r < R; ++r) {
                const __m512 wv = _mm512_set1_ps(w[(k + s) * R + r]);
#pragma GCC unroll 16
                for (int v = 0; v < NV; ++v) acc[s][r][v] = _mm512_fmadd_ps(wv, xv[v], acc[s][r][v]);
            }
        }
    }
    for (; k < inputs; ++k) {
        __m512 xv[NV];
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) xv[v] = _mm512_load_ps(in + k * kTile + v * kLanes);
#pragma GCC unroll 16
        for (int r = 0; r < R; ++r) {
            const __m512 wv = _mm512_set1_ps(w[k * R + r]);
#pragma GCC unroll 16
            for (int v = 0; v < NV; ++v) acc[0][r][v] = _mm512_fmadd_ps(wv, xv[v], acc[0][r][v]);
        }
    }
    const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            __m512 a = acc[0][r][v];
#pragma GCC unroll 16
            for (int s = 1; s < S; ++s) a = _mm512_add_ps(a, acc[s][r][v]);
            if (relu) a = _mm512_max_ps(a, zero);
            sink(r, v, a);
        }
    }
}

/// The last outputs % kBlock neurons of a layer.
template <int NV, class Sink, int... Rs>
MLPSLAM_DETAIL_TARGET_AVX512 inline void dense_remainder(std::size_t rem, const float* w, const float* b,
                                                         const float* in, std::size_t inputs, bool relu,
                                                         const Sink& sink, std::integer_sequence<int, Rs...>) noexcept {
    ((rem == static_cast<std::size_t>(Rs + 1) ? dense_block<Rs + 1, NV>(w, b, in, inputs, relu, sink) : void()), ...);
}

/// One layer on a tile: rows of `in` (inputs x kTile) to rows of `out` (outputs x kTile).
template <int NV>
MLPSLAM_DETAIL_TARGET_AVX512 inline void dense_layer(const PackedMlp& m, const PackedMlpLayer& layer, const float* in,
                                                     float* out, bool relu) noexcept {
    const float* w = m.weights.data() + layer.weight_offset;
    const float* b = m.bias.data() + layer.bias_offset;
    std::size_t j0 = 0;
    for (; j0 + kBlock <= layer.outputs; j0 += kBlock)
        dense_block<kBlock, NV>(w + j0 * layer.inputs, b + j0, in, layer.inputs, relu, StoreRows{out + j0 * kTile});
    if (j0 < layer.outputs)
        dense_remainder<NV>(layer.outputs - j0, w + j0 * layer.inputs, b + j0, in, layer.inputs, relu,
                            StoreRows{out + j0 * kTile}, std::make_integer_sequence<int, kBlock - 1>{});
}

/// The last hidden layer (ReLU) and the output layer in one pass: writes the two logit rows
/// (2 x kTile) into `logits`.
template <int NV>
MLPSLAM_DETAIL_TARGET_AVX512 inline void dense_last_two(const PackedMlp& m, const PackedMlpLayer& hidden,
                                                        const PackedMlpLayer& output, const float* in,
                                                        float* logits) noexcept {
    const float* w = m.weights.data() + hidden.weight_offset;
    const float* b = m.bias.data() + hidden.bias_offset;
    const float* w_out = m.weights.data() + output.weight_offset;  // one block of 2 neurons, k-major
    const float* b_out = m.bias.data() + output.bias_offset;
    __m512 acc[2][2][NV];
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
        acc[0][0][v] = _mm512_set1_ps(b_out[0]);
        acc[0][1][v] = _mm512_set1_ps(b_out[1]);
        acc[1][0][v] = _mm512_setzero_ps();
        acc[1][1][v] = _mm512_setzero_ps();
    }
    std::size_t j0 = 0;
    for (; j0 + kBlock <= hidden.outputs; j0 += kBlock)
        dense_block<kBlock, NV>(w + j0 * hidden.inputs, b + j0, in, hidden.inputs, true, AccumulateLogits<NV>{w_out, j0, acc});
    if (j0 < hidden.outputs)
        dense_remainder<NV>(hidden.outputs - j0, w + j0 * hidden.inputs, b + j0, in, hidden.inputs, true,
                            AccumulateLogits<NV>{w_out, j0, acc}, std::make_integer_sequence<int, kBlock - 1>{});
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
        _mm512_store_ps(logits + v * kLanes, _mm512_add_ps(acc[0][0][v], acc[1][0][v]));
        _mm512_store_ps(logits + kTile + v * kLanes, _mm512_add_ps(acc[0][1][v], acc[1][1][v]));
    }
}

/// Points [i0, i0 + n) with 16 * (NV - 1) < n <= 16 * NV, through every layer.
template <int NV>
MLPSLAM_DETAIL_TARGET_AVX512 inline void forward_tile(const PackedMlp& m, FeatureView x, std::size_t i0, std::size_t n,
                                                      float* workspace, const MlpOutputs& out) noexcept {
    float* a = workspace;
    float* h = workspace + m.max_width * kTile;
    for (std::size_t d = 0; d < m.dims; ++d) {
        const float* row = x.data + d * x.stride + i0;
        const bool log1p = (m.log1p_mask >> d) & 1u;
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            const std::size_t left = n - static_cast<std::size_t>(v) * kLanes;
            __m512 xv = left >= kLanes ? _mm512_loadu_ps(row + v * kLanes)
                                       : _mm512_maskz_loadu_ps(static_cast<__mmask16>((1u << left) - 1u), row + v * kLanes);
            if (log1p) xv = log1p_ps(xv);
            _mm512_store_ps(a + d * kTile + v * kLanes, xv);
        }
    }
    float* in = a;
    const std::size_t layers = m.layers.size();
    // Every layer but the last two through L1; the last hidden layer fused with the output layer.
    const std::size_t separate = layers >= 2 ? layers - 2 : layers;
    for (std::size_t l = 0; l < separate; ++l) {
        dense_layer<NV>(m, m.layers[l], in, h, l + 1 < layers);
        std::swap(in, h);
    }
    if (layers >= 2) {
        dense_last_two<NV>(m, m.layers[layers - 2], m.layers[layers - 1], in, h);
        std::swap(in, h);
    }
    if (out.labels && !out.logits && !out.scores) {
        // Labels only (classify): compare and store bytes in vector registers.
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            const std::size_t left = n - static_cast<std::size_t>(v) * kLanes;
            const __mmask16 gt = _mm512_cmp_ps_mask(_mm512_load_ps(in + kTile + v * kLanes),
                                                    _mm512_load_ps(in + v * kLanes), _CMP_GT_OQ);
            const __m128i bytes = _mm_maskz_set1_epi8(gt, 1);
            const __mmask16 keep = left >= kLanes ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << left) - 1u);
            _mm_mask_storeu_epi8(out.labels + i0 + static_cast<std::size_t>(v) * kLanes, keep, bytes);
        }
        return;
    }
    write_mlp_tile_outputs(in, in + kTile, i0, n, out);
}

/// Batches smaller than this run the neurons-in-lanes kernel: a points-in-lanes tile would
/// compute 16 lanes for a handful of points.
inline constexpr std::size_t kSmallBatch = 8;

/// CV zmm of output neurons (16 each) starting at neuron `j0` of a layer, for one point whose
/// inputs are `in` (padded): acc = b + sum_k W'(:, k) in_k in S interleaved partial sums.
template <int CV>
MLPSLAM_DETAIL_TARGET_AVX512 inline void dense_neurons(const float* __restrict wt, std::size_t padded_outputs,
                                                       const float* __restrict b, const float* __restrict in,
                                                       std::size_t inputs, float* __restrict out, bool relu) noexcept {
    constexpr int S = CV >= 3 ? 2 : 4;
    __m512 acc[S][CV];
#pragma GCC unroll 16
    for (int v = 0; v < CV; ++v) {
        acc[0][v] = _mm512_load_ps(b + v * kLanes);
#pragma GCC unroll 16
        for (int s = 1; s < S; ++s) acc[s][v] = _mm512_setzero_ps();
    }
    std::size_t k = 0;
    for (; k + S <= inputs; k += S) {
#pragma GCC unroll 16
        for (int s = 0; s < S; ++s) {
            const __m512 xk = _mm512_set1_ps(in[k + s]);
            const float* row = wt + (k + s) * padded_outputs;
#pragma GCC unroll 16
            for (int v = 0; v < CV; ++v) acc[s][v] = _mm512_fmadd_ps(_mm512_load_ps(row + v * kLanes), xk, acc[s][v]);
        }
    }
    for (; k < inputs; ++k) {
        const __m512 xk = _mm512_set1_ps(in[k]);
        const float* row = wt + k * padded_outputs;
#pragma GCC unroll 16
        for (int v = 0; v < CV; ++v) acc[0][v] = _mm512_fmadd_ps(_mm512_load_ps(row + v * kLanes), xk, acc[0][v]);
    }
#pragma GCC unroll 16
    for (int v = 0; v < CV; ++v) {
        __m512 a = acc[0][v];
#pragma GCC unroll 16
        for (int s = 1; s < S; ++s) a = _mm512_add_ps(a, acc[s][v]);
        if (relu) a = _mm512_max_ps(a, _mm512_setzero_ps());
        _mm512_store_ps(out + v * kLanes, a);
    }
}

/// One point through every layer with output neurons in the lanes (small batches).
/// `workspace` holds 2 x round_up(max_width, 16) floats.
MLPSLAM_DETAIL_TARGET_AVX512 inline void forward_point(const PackedMlp& m, FeatureView x, std::size_t i,
                                                       float* workspace, std::size_t buffer_floats,
                                                       const MlpOutputs& out) noexcept {
    float* a = workspace;
    float* h = workspace + buffer_floats;
    alignas(64) float raw[kLanes] = {};
    for (std::size_t d = 0; d < m.dims; ++d) raw[d] = x.data[d * x.stride + i];
    const __m512 v = _mm512_load_ps(raw);
    _mm512_store_ps(a, _mm512_mask_blend_ps(static_cast<__mmask16>(m.log1p_mask), v, log1p_ps(v)));
    float* in = a;
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const PackedMlpLayer& layer = m.layers[l];
        const float* wt = m.transposed.data() + layer.transposed_offset;
        const float* b = m.padded_bias.data() + layer.padded_bias_offset;
        const bool relu = l + 1 < m.layers.size();
        std::size_t j0 = 0;
        for (; j0 + 4 * kLanes <= layer.padded_outputs; j0 += 4 * kLanes)
            dense_neurons<4>(wt + j0, layer.padded_outputs, b + j0, in, layer.inputs, h + j0, relu);
        switch ((layer.padded_outputs - j0) / kLanes) {
            case 3: dense_neurons<3>(wt + j0, layer.padded_outputs, b + j0, in, layer.inputs, h + j0, relu); break;
            case 2: dense_neurons<2>(wt + j0, layer.padded_outputs, b + j0, in, layer.inputs, h + j0, relu); break;
            case 1: dense_neurons<1>(wt + j0, layer.padded_outputs, b + j0, in, layer.inputs, h + j0, relu); break;
            default: break;
        }
        std::swap(in, h);
    }
    write_mlp_tile_outputs(in, in + 1, i, 1, out);
}

/// Forward pass of a whole batch; `workspace` is 64-byte aligned with workspace_floats(m.max_width) floats.
MLPSLAM_DETAIL_TARGET_AVX512 inline void mlp_forward(const PackedMlp& m, FeatureView x, float* workspace,
                                                     const MlpOutputs& out) noexcept {
    if (x.count < kSmallBatch) {
        const std::size_t buffer = round_up(m.max_width, kLanes);
        for (std::size_t i = 0; i < x.count; ++i) forward_point(m, x, i, workspace, buffer, out);
        return;
    }
    std::size_t i0 = 0;
    for (; i0 + kTile <= x.count; i0 += kTile) forward_tile<kMaxVectors>(m, x, i0, kTile, workspace, out);
    const std::size_t rem = x.count - i0;
    if (rem == 0) return;
    if (rem <= kLanes) forward_tile<1>(m, x, i0, rem, workspace, out);
    else forward_tile<2>(m, x, i0, rem, workspace, out);
    static_assert(kMaxVectors == 2, "extend the tail dispatch");
}

}  // namespace mlpslam::detail::avx512

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif
