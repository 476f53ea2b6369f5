// The Eigen reference of bench_mlp compiled with -march=native (the strongest Eigen a user would
// build on this machine: AVX-512 packets where the CPU has them), in its own shared library with
// hidden visibility (see benchmarks/CMakeLists.txt): only these three functions are exported.

#include "mlp_eigen_reference.hpp"

#define MLPSLAM_BENCH_EXPORT __attribute__((visibility("default")))

namespace mlpslam::bench {

struct EigenNativeMlp {
    EigenMlp mlp;
};

MLPSLAM_BENCH_EXPORT EigenNativeMlp* eigen_native_create(const MlpModel& model) { return new EigenNativeMlp{EigenMlp(model)}; }
MLPSLAM_BENCH_EXPORT void eigen_native_classify(EigenNativeMlp* mlp, FeatureView x, std::uint8_t* labels) {
    mlp->mlp.classify(x, labels);
}
MLPSLAM_BENCH_EXPORT void eigen_native_destroy(EigenNativeMlp* mlp) { delete mlp; }

}  // namespace mlpslam::bench
