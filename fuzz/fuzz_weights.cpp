// MLP weights: load; whatever loads is saved and loaded again, and saving that gives the same
// text (load-save-load identical). Only the public parse_mlp / write_mlp are used.
#include "fuzz_common.hpp"

#include <mlpslam/mlp/io.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    MlpModel model;
    try {
        model = parse_mlp(in, "fuzz.mlp");
    } catch (const DataError&) {
        return 0;
    }
    std::ostringstream first;
    write_mlp(first, model);
    std::istringstream again(first.str());
    MlpModel back;
    try {
        back = parse_mlp(again, "saved.mlp");
    } catch (const DataError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        mlpslam_fuzz::require(false, "the reader refused what the writer wrote");
    }
    std::ostringstream second;
    write_mlp(second, back);
    mlpslam_fuzz::require(second.str() == first.str(), "load-save-load is not identical");
    return 0;
}
