#pragma once
// The shipped default model (data/models/default.txt), embedded in the program at build time
// (tools/CMakeLists.txt, cmake/mlpslamEmbedText.cmake; only default_model.cpp includes the
// generated text, so a new model rebuilds one small file): what `run` and `demo` use without --model.

#include <mlpslam/mlp/model.hpp>

#include <string_view>

namespace mlpslam::cli {

/// Where the embedded model comes from, for messages and reports.
inline constexpr const char* kDefaultModelName = "data/models/default.txt (embedded)";

/// The embedded text of data/models/default.txt.
[[nodiscard]] std::string_view default_model_text() noexcept;

/// The embedded default model. @throws DataError if the embedded text does not parse.
[[nodiscard]] MlpModel default_model();

}  // namespace mlpslam::cli
