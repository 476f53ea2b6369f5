#include <catch2/catch.hpp>
#include <mlpslam/mlpslam.hpp>
TEST_CASE("umbrella header compiles") { REQUIRE(std::string(mlpslam::kVersion) == "0.1.0"); }
