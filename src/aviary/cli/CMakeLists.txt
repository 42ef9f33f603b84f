aviary_library(cli
  SOURCES cli.cc calib_commands.cc sim_commands.cc eval_commands.cc wild_commands.cc
          social_commands.cc detect_commands.cc train_commands.cc reconstruct_commands.cc
          track_commands.cc pipeline_commands.cc stage_options.cc
  PUBLIC_DEPS aviary_pipeline aviary_sim aviary_track aviary_reconstruct aviary_detect_learned
              aviary_detect aviary_social aviary_wild aviary_io aviary_calib aviary_util
  PRIVATE_DEPS CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(aviary main.cc)
target_link_libraries(aviary PRIVATE aviary_cli)
aviary_test(cli_test
  SOURCES cli_test.cc wild_commands_test.cc social_commands_test.cc detect_commands_test.cc
          reconstruct_commands_test.cc track_commands_test.cc train_commands_test.cc
          pipeline_commands_test.cc
  DEPS aviary_cli aviary_wild_testing aviary_testing opencv_core opencv_imgproc opencv_videoio
       nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE AVIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
