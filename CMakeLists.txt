cmake_minimum_required(VERSION 3.25)
project(aviary VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(AVIARY_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra)
if(AVIARY_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d videoio video imgcodecs)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

enable_testing()
include(GoogleTest)
include(cmake/aviary.cmake)

# Absolute path of the shared third-party data (../shared/data relative to the project root);
# tests that need it fail loudly when it is missing.
set(AVIARY_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

add_subdirectory(src/aviary/util)
add_subdirectory(src/aviary/geometry)
add_subdirectory(src/aviary/calib)
add_subdirectory(src/aviary/io)
add_subdirectory(src/aviary/wild)
add_subdirectory(src/aviary/sim)
add_subdirectory(src/aviary/cli)
add_subdirectory(bench)
