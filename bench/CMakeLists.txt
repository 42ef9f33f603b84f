# Benchmarks print figures (`make bench`); they are built with everything else so that
# they cannot rot, but never run by ctest.
add_executable(geometry_bench geometry_bench.cc)
target_link_libraries(geometry_bench PRIVATE aviary_geometry benchmark::benchmark opencv_core opencv_calib3d)
