configure_file(version.h.in ${PROJECT_BINARY_DIR}/src/aviary/util/version.h @ONLY)
aviary_library(util
  SOURCES atomic_file.cc options.cc log.cc csv.cc linear_assignment.cc toml_file.cc
  PUBLIC_DEPS fmt::fmt spdlog::spdlog Eigen3::Eigen
  PRIVATE_DEPS CLI11::CLI11 tomlplusplus::tomlplusplus)
aviary_library(testing SOURCES testing.cc PUBLIC_DEPS GTest::gtest aviary_util)
aviary_test(util_test SOURCES atomic_file_test.cc options_test.cc ids_test.cc csv_test.cc linear_assignment_test.cc DEPS aviary_util aviary_testing CLI11::CLI11)
target_compile_definitions(aviary_testing PRIVATE AVIARY_SHARED_DATA_DIR="${AVIARY_SHARED_DATA_DIR}")
