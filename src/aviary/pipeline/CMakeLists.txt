aviary_library(pipeline
  SOURCES run.cc wild_benchmark.cc
  PUBLIC_DEPS aviary_track aviary_reconstruct aviary_detect aviary_wild aviary_io aviary_util
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
aviary_test(pipeline_test
  SOURCES run_test.cc
  DEPS aviary_pipeline aviary_sim aviary_testing TBB::tbb nlohmann_json::nlohmann_json)
