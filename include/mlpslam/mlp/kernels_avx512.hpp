#pragma once
/// @file mlp/kernels_avx512.hpp
/// Over 300 lines: the AVX-512 kernels: the dense layer blocks and the fused small-model path at 16 lanes.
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

#include <algorithm>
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

inline constexpr std::size_t kChunk = 8 * kTile;  ///< points whose inputs are scaled in one pass before their tiles run

/// Floats of workspace the kernel needs for a model whose widest layer is `max_width` and that
/// reads `dims` features: two ping-pong tile buffers and the scaled inputs of one chunk.
[[nodiscard]] constexpr std::size_t workspace_floats(std::size_t max_width, std::size_t dims) noexcept {
    return 2 * max_width * kTile + dims * kChunk;
}

/// Range-reduction tables of log1p_ps, indexed by the top 5 mantissa bits i of u:
/// kLog1pInv[i] = float(1 / (1 + (i + 0.5) / 32)) (exactly 1 for i = 0, so that no table term
/// cancels against the polynomial near u = 1), kLog1pLogC[i] = float(-log(double(kLog1pInv[i]))).
/// tests/test_mlp_kernels.cpp recomputes both.
alignas(64) inline constexpr float kLog1pInv[32] = {
    1.0f,        0.95522386f, 0.92753625f, 0.90140843f, 0.8767123f,  0.85333335f, 0.83116883f, 0.8101266f,
    0.79012346f, 0.7710843f,  0.7529412f,  0.7356322f,  0.71910113f, 0.7032967f,  0.68817204f, 0.67368424f,
    0.6597938f,  0.64646465f, 0.63366336f, 0.6213592f,  0.60952383f, 0.5981308f,  0.58715594f, 0.5765766f,
    0.5663717f,  0.5565217f,  0.5470086f,  0.53781515f, 0.5289256f,  0.5203252f,  0.512f,       0.503937f};
alignas(64) inline constexpr float kLog1pLogC[32] = {
    0.0f,        0.04580956f, 0.0752234f,  0.10379681f, 0.13157636f, 0.15860501f, 0.18492234f, 0.21056475f,
    0.23556606f, 0.25995755f, 0.28376815f, 0.30702505f, 0.32975328f, 0.3519764f,  0.3737164f,  0.39499375f,
    0.41582793f, 0.43623677f, 0.45623744f, 0.4758459f,  0.49507722f, 0.51394576f, 0.53246486f, 0.5506471f,
    0.56850475f, 0.5860491f,  0.6032908f,  0.62024033f, 0.6369075f,  0.6533013f,  0.6694306f,  0.685304f};

/// log1p(max(x, 0)) per lane. u = 1 + x = 2^e m with m in [1, 2) (getexp, getmant); a 32-entry
/// table (two-register permute) gives inv ~ 1/m and log(1/inv), so r = m inv - 1 (one rounding,
/// |r| < 1/32) and log(u) = e ln2 + log(1/inv) + log1p(r), log1p(r) by its Taylor polynomial to r^5
/// (truncation < 5e-9 relative); plus the rounding of u, (x - (u - 1)) / u, taken to first order
/// as (x - (u - 1)) (2 - u) for u < 2 and dropped above (where it is under 2^-24 of the result).
/// Relative error at most 1.7e-7 (swept 1e-17 .. 3e38 against double log1p while developing;
/// the tests check 1e-6). About 22 instructions, 10 of them on the FMA pipes, where the Cephes
/// polynomial with a division took about 33 and 18.
MLPSLAM_DETAIL_TARGET_AVX512 inline __m512 log1p_ps(__m512 x) noexcept {
    const __m512 one = _mm512_set1_ps(1.0f);
    x = _mm512_max_ps(x, _mm512_setzero_ps());  // NaN -> 0, as scale_feature
    const __m512 u = _mm512_add_ps(one, x);
    const __m512 below_two = _mm512_max_ps(_mm512_sub_ps(_mm512_set1_ps(2.0f), u), _mm512_setzero_ps());
    const __m512 c = _mm512_fmadd_ps(_mm512_sub_ps(x, _mm512_sub_ps(u, one)), below_two,
                                     _mm512_setzero_ps());
    const __m512 e = _mm512_getexp_ps(u);
    const __m512 m = _mm512_getmant_ps(u, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero);
    const __m512i idx = _mm512_srli_epi32(_mm512_castps_si512(u), 18);  // permutex2var reads bits 0-4
    const __m512 inv = _mm512_permutex2var_ps(_mm512_load_ps(kLog1pInv), idx, _mm512_load_ps(kLog1pInv + 16));
    const __m512 log_c = _mm512_permutex2var_ps(_mm512_load_ps(kLog1pLogC), idx, _mm512_load_ps(kLog1pLogC + 16));
    const __m512 r = _mm512_fmsub_ps(m, inv, one);
    const __m512 r2 = _mm512_mul_ps(r, r);
    const __m512 p = _mm512_fmadd_ps(_mm512_set1_ps(0.2f), r2,
                                     _mm512_fmadd_ps(_mm512_set1_ps(-0.25f), r, _mm512_set1_ps(1.0f / 3.0f)));
    const __m512 y = _mm512_fmadd_ps(p, _mm512_mul_ps(r2, r), _mm512_fmadd_ps(_mm512_set1_ps(-0.5f), r2, r));
    // e ln2 as 0.693359375 e (exact) - 2.12194440e-4 e.
    const __m512 hi = _mm512_fmadd_ps(e, _mm512_set1_ps(0.693359375f), log_c);
    const __m512 lo = _mm512_add_ps(y, _mm512_fmadd_ps(e, _mm512_set1_ps(-2.12194440e-4f), c));
    const __m512 inf = _mm512_set1_ps(__builtin_inff());
    return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(x, inf, _CMP_EQ_OQ), _mm512_add_ps(hi, lo), inf);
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

/// Scales the inputs of points [i0, i0 + n), n <= kChunk, into `pre`, tile by tile: tile t's
/// feature d at pre[(t * dims + d) * kTile], zeros past n. One pass over the whole chunk, so the
/// log1p of many vectors are independent and overlap, instead of one tile's few log1p forming a
/// latency chain in front of that tile's layers.
MLPSLAM_DETAIL_TARGET_AVX512 inline void scale_chunk(const PackedMlp& m, FeatureView x, std::size_t i0, std::size_t n,
                                                     float* __restrict pre) noexcept {
    const std::size_t full = n / kLanes;
    const std::size_t left = n % kLanes;
    const __mmask16 tail = static_cast<__mmask16>((1u << left) - 1u);
    const std::size_t tile_floats = m.dims * kTile;
    for (std::size_t d = 0; d < m.dims; ++d) {
        const float* row = x.data + d * x.stride + i0;
        float* dst = pre + d * kTile;
        const bool log1p = (m.log1p_mask >> d) & 1u;
        // Vector v of the chunk goes to tile v / 2, half v % 2.
        if (log1p)
            for (std::size_t v = 0; v < full; ++v)
                _mm512_store_ps(dst + (v / kMaxVectors) * tile_floats + (v % kMaxVectors) * kLanes,
                                log1p_ps(_mm512_loadu_ps(row + v * kLanes)));
        else
            for (std::size_t v = 0; v < full; ++v)
                _mm512_store_ps(dst + (v / kMaxVectors) * tile_floats + (v % kMaxVectors) * kLanes,
                                _mm512_loadu_ps(row + v * kLanes));
        if (left != 0) {
            const __m512 xv = _mm512_maskz_loadu_ps(tail, row + full * kLanes);
            _mm512_store_ps(dst + (full / kMaxVectors) * tile_floats + (full % kMaxVectors) * kLanes,
                            log1p ? log1p_ps(xv) : xv);
        }
    }
}

/// Points [i0, i0 + n) with 16 * (NV - 1) < n <= 16 * NV, whose scaled inputs are the tile at
/// `scaled` (scale_chunk), through every layer.
template <int NV>
MLPSLAM_DETAIL_TARGET_AVX512 inline void forward_tile(const PackedMlp& m, const float* scaled, std::size_t i0,
                                                      std::size_t n, float* workspace, const MlpOutputs& out) noexcept {
    float* a = workspace;
    float* h = workspace + m.max_width * kTile;
    const float* in = scaled;
    const std::size_t layers = m.layers.size();
    // Every layer but the last two through L1; the last hidden layer fused with the output layer.
    const std::size_t separate = layers >= 2 ? layers - 2 : layers;
    float* next = a;
    for (std::size_t l = 0; l < separate; ++l) {
        dense_layer<NV>(m, m.layers[l], in, next, l + 1 < layers);
        in = next;
        next = next == a ? h : a;
    }
    if (layers >= 2) {
        dense_last_two<NV>(m, m.layers[layers - 2], m.layers[layers - 1], in, next);
        in = next;
    }
    if (out.labels && !out.logits && !out.scores) {
        // Labels only (classify): compare and store bytes in vector registers; a margin (a
        // threshold other than 0.5) compares logit 1 - logit 0 with it, as write_mlp_tile_outputs.
        const bool argmax = out.label_margin == 0.0f;
        const __m512 margin = _mm512_set1_ps(out.label_margin);
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) {
            const std::size_t left = n - static_cast<std::size_t>(v) * kLanes;
            const __m512 l1 = _mm512_load_ps(in + kTile + v * kLanes), l0 = _mm512_load_ps(in + v * kLanes);
            const __mmask16 gt = argmax ? _mm512_cmp_ps_mask(l1, l0, _CMP_GT_OQ)
                                        : _mm512_cmp_ps_mask(_mm512_sub_ps(l1, l0), margin, _CMP_GT_OQ);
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

/// Forward pass of a whole batch, kChunk points at a time; `workspace` is 64-byte aligned with
/// workspace_floats(m.max_width, m.dims) floats.
MLPSLAM_DETAIL_TARGET_AVX512 inline void mlp_forward(const PackedMlp& m, FeatureView x, float* workspace,
                                                     const MlpOutputs& out) noexcept {
    if (x.count < kSmallBatch) {
        const std::size_t buffer = round_up(m.max_width, kLanes);
        for (std::size_t i = 0; i < x.count; ++i) forward_point(m, x, i, workspace, buffer, out);
        return;
    }
    float* pre = workspace + 2 * m.max_width * kTile;
    for (std::size_t c0 = 0; c0 < x.count; c0 += kChunk) {
        const std::size_t chunk = std::min(kChunk, x.count - c0);
        scale_chunk(m, x, c0, chunk, pre);
        std::size_t t = 0;
        for (; (t + 1) * kTile <= chunk; ++t)
            forward_tile<kMaxVectors>(m, pre + t * m.dims * kTile, c0 + t * kTile, kTile, workspace, out);
        const std::size_t rem = chunk - t * kTile;
        if (rem == 0) continue;
        if (rem <= kLanes) forward_tile<1>(m, pre + t * m.dims * kTile, c0 + t * kTile, rem, workspace, out);
        else forward_tile<2>(m, pre + t * m.dims * kTile, c0 + t * kTile, rem, workspace, out);
        static_assert(kMaxVectors == 2, "extend the tail dispatch");
    }
}

}  // namespace mlpslam::detail::avx512

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif
