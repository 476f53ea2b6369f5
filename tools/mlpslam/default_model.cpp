// The embedded default model (see default_model.hpp).

#include "mlpslam/default_model.hpp"

#include <mlpslam/default_model_text.hpp>
#include <mlpslam/mlp/io.hpp>

#include <sstream>
#include <string>

namespace mlpslam::cli {

std::string_view default_model_text() noexcept { return kDefaultModelText; }

MlpModel default_model() {
    std::istringstream in{std::string(kDefaultModelText)};
    return parse_mlp(in, kDefaultModelName);
}

}  // namespace mlpslam::cli
