aviary_library(sim
  SOURCES scene.cc behaviour.cc annotate.cc external.cc simulate.cc
  PUBLIC_DEPS aviary_wild aviary_calib aviary_geometry Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
aviary_test(sim_test
  SOURCES behaviour_test.cc simulate_test.cc social_truth_test.cc
  DEPS aviary_sim aviary_social aviary_testing)
