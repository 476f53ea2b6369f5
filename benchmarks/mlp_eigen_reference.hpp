#pragma once
// The Eigen batched-GEMM reference for bench_mlp, written the obvious way: the normaliser on the
// whole batch, then per layer H = (W * X).colwise() + b and ReLU, with Eigen::MatrixXf, buffers
// kept between calls (noalias products into preallocated matrices, so no allocation per batch).
// Compiled three times: into bench_mlp with the project's flags, and into hidden-visibility shared
// libraries with -mavx2 -mfma (mlp_eigen_avx2.cpp) and with -march=native (mlp_eigen_native.cpp),
// so the builds of Eigen never mix.

#include <mlpslam/features.hpp>
#include <mlpslam/mlp/model.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mlpslam::bench {

class EigenMlp {
public:
    explicit EigenMlp(const MlpModel& model) : model_(model) {
        for (const auto& l : model.layers) {
            Eigen::MatrixXf w(static_cast<Eigen::Index>(l.outputs), static_cast<Eigen::Index>(l.inputs));
            for (std::size_t j = 0; j < l.outputs; ++j)
                for (std::size_t k = 0; k < l.inputs; ++k) w(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) = l.w(j, k);
            weights_.push_back(w);
            biases_.push_back(Eigen::Map<const Eigen::VectorXf>(l.bias.data(), static_cast<Eigen::Index>(l.outputs)));
            h_.emplace_back();
        }
    }

    void classify(FeatureView x, std::uint8_t* labels) {
        const auto n = static_cast<Eigen::Index>(x.count);
        const std::size_t d_in = model_.input_dims();
        x_.resize(static_cast<Eigen::Index>(d_in), n);
        for (std::size_t d = 0; d < d_in; ++d) {
            const Eigen::Map<const Eigen::ArrayXf> row(x.data + d * x.stride, n);
            const float m = model_.normalizer.mean[d], inv = 1.0f / model_.normalizer.stddev[d];
            if (model_.normalizer.scaling[d] == FeatureScaling::Log1p)
                x_.row(static_cast<Eigen::Index>(d)) = ((row.max(0.0f).log1p() - m) * inv).matrix().transpose();
            else
                x_.row(static_cast<Eigen::Index>(d)) = ((row - m) * inv).matrix().transpose();
        }
        const Eigen::MatrixXf* in = &x_;
        for (std::size_t l = 0; l < weights_.size(); ++l) {
            Eigen::MatrixXf& h = h_[l];
            h.resize(weights_[l].rows(), n);
            h.noalias() = weights_[l] * *in;
            h.colwise() += biases_[l];
            if (l + 1 < weights_.size()) h = h.cwiseMax(0.0f);
            in = &h;
        }
        for (Eigen::Index i = 0; i < n; ++i) labels[i] = (*in)(1, i) > (*in)(0, i) ? 1 : 0;
    }

private:
    MlpModel model_;
    std::vector<Eigen::MatrixXf> weights_;
    std::vector<Eigen::VectorXf> biases_;
    Eigen::MatrixXf x_;
    std::vector<Eigen::MatrixXf> h_;
};

// Entry points of the AVX2+FMA build (mlp_eigen_avx2.cpp, a separate shared library).
struct EigenAvx2Mlp;
EigenAvx2Mlp* eigen_avx2_create(const MlpModel& model);
void eigen_avx2_classify(EigenAvx2Mlp* mlp, FeatureView x, std::uint8_t* labels);
void eigen_avx2_destroy(EigenAvx2Mlp* mlp);
/// Whether the library was really compiled with AVX2 and FMA (Eigen's vector path).
bool eigen_avx2_compiled_with_fma();

// Entry points of the -march=native build (mlp_eigen_native.cpp, a separate shared library).
struct EigenNativeMlp;
EigenNativeMlp* eigen_native_create(const MlpModel& model);
void eigen_native_classify(EigenNativeMlp* mlp, FeatureView x, std::uint8_t* labels);
void eigen_native_destroy(EigenNativeMlp* mlp);

}  // namespace mlpslam::bench
