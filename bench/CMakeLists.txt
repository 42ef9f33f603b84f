# Benchmarks print figures (`make bench`); they are built with everything else so that
# they cannot rot, but never run by ctest.
add_executable(geometry_bench geometry_bench.cc)
target_link_libraries(geometry_bench PRIVATE aviary_geometry benchmark::benchmark opencv_core opencv_calib3d)
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE aviary_sim benchmark::benchmark opencv_core opencv_videoio TBB::tbb)
add_executable(render_stills render_stills.cc)
target_link_libraries(render_stills PRIVATE aviary_sim opencv_core opencv_imgproc opencv_imgcodecs)
add_executable(social_bench social_bench.cc)
target_link_libraries(social_bench PRIVATE aviary_social benchmark::benchmark)
add_executable(learned_segmenter_bench learned_segmenter_bench.cc)
target_link_libraries(learned_segmenter_bench PRIVATE aviary_detect_learned benchmark::benchmark opencv_core opencv_imgproc)
