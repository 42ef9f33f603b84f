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
add_executable(detect_bench detect_bench.cc)
target_link_libraries(detect_bench PRIVATE aviary_detect aviary_sim benchmark::benchmark opencv_core
                      opencv_imgproc opencv_video TBB::tbb)
target_compile_definitions(detect_bench PRIVATE
  AVIARY_DETECT_TESTDATA="${PROJECT_SOURCE_DIR}/src/aviary/detect/testdata")
add_executable(reconstruct_bench reconstruct_bench.cc)
target_link_libraries(reconstruct_bench PRIVATE aviary_reconstruct aviary_sim aviary_calib benchmark::benchmark TBB::tbb)
add_executable(dump_dbscan dump_dbscan.cc)
target_link_libraries(dump_dbscan PRIVATE aviary_reconstruct)
add_executable(track_bench track_bench.cc)
target_link_libraries(track_bench PRIVATE aviary_track benchmark::benchmark)
# Not a Google Benchmark: the tracker's figures on a simulated scene (docs/track.md).
add_executable(track_scene track_scene.cc)
target_link_libraries(track_scene PRIVATE aviary_track aviary_wild)
add_executable(learned_segmenter_bench learned_segmenter_bench.cc)
target_link_libraries(learned_segmenter_bench PRIVATE aviary_detect_learned benchmark::benchmark opencv_core opencv_imgproc)
