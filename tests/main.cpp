// Catch2's main for both test executables, with one extra leading option:
//   --skip-unless-cpu avx2|avx512   exit 77 (ctest's SKIP_RETURN_CODE) without running anything
//                                    when the CPU lacks that MLP backend's instruction set.
// Catch2 v2 has no SKIP, so a case that would compare nothing reports itself skipped this way.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <mlpslam/mlp/classifier.hpp>

#include <cstdio>
#include <string_view>
#include <vector>

int main(int argc, char** argv) {
    constexpr int kSkipped = 77;
    std::vector<char*> args(argv, argv + argc);
    if (args.size() >= 3 && std::string_view(args[1]) == "--skip-unless-cpu") {
        mlpslam::MlpBackend backend{};
        try {
            backend = mlpslam::parse_mlp_backend(args[2]);
        } catch (const mlpslam::InvalidArgument& e) {
            std::fprintf(stderr, "--skip-unless-cpu: %s\n", e.what());
            return 2;
        }
        if (!mlpslam::mlp_backend_available(backend)) {
            std::printf("skipped: this CPU lacks %s\n", args[2]);
            return kSkipped;
        }
        args.erase(args.begin() + 1, args.begin() + 3);
    }
    return Catch::Session().run(static_cast<int>(args.size()), args.data());
}
