// The Eigen reference of bench_mlp compiled with -mavx2 -mfma, in its own shared library with
// hidden visibility (see benchmarks/CMakeLists.txt): only these four functions are exported.

#include "mlp_eigen_reference.hpp"

#define MLPSLAM_BENCH_EXPORT __attribute__((visibility("default")))

namespace mlpslam::bench {

struct EigenAvx2Mlp {
    EigenMlp mlp;
};

MLPSLAM_BENCH_EXPORT EigenAvx2Mlp* eigen_avx2_create(const MlpModel& model) { return new EigenAvx2Mlp{EigenMlp(model)}; }
MLPSLAM_BENCH_EXPORT void eigen_avx2_classify(EigenAvx2Mlp* mlp, FeatureView x, std::uint8_t* labels) {
    mlp->mlp.classify(x, labels);
}
MLPSLAM_BENCH_EXPORT void eigen_avx2_destroy(EigenAvx2Mlp* mlp) { delete mlp; }
MLPSLAM_BENCH_EXPORT bool eigen_avx2_compiled_with_fma() {
#if defined(__AVX2__) && defined(__FMA__) && defined(EIGEN_VECTORIZE_AVX2) && defined(EIGEN_VECTORIZE_FMA)
    return true;
#else
    return false;
#endif
}

}  // namespace mlpslam::bench
