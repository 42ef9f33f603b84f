aviary_library(sim
  SOURCES scene.cc behaviour.cc annotate.cc external.cc simulate.cc render.cc
          render_background.cc render_birds.cc render_shadows.cc matroska_uids.cc
          recording_writer.cc h264_writer.cc
  PUBLIC_DEPS aviary_wild aviary_calib aviary_geometry Eigen3::Eigen opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgproc opencv_videoio TBB::tbb
               spdlog::spdlog PkgConfig::FFMPEG)
aviary_test(sim_test
  SOURCES behaviour_test.cc simulate_test.cc social_truth_test.cc
  DEPS aviary_sim aviary_social aviary_testing)
aviary_test(sim_render_test
  SOURCES render_test.cc recording_writer_test.cc h264_writer_test.cc
  DEPS aviary_sim aviary_io aviary_testing opencv_core opencv_imgproc opencv_videoio TBB::tbb
       nlohmann_json::nlohmann_json)
