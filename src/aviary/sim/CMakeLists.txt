aviary_library(sim
  SOURCES scene.cc behaviour.cc annotate.cc
  PUBLIC_DEPS aviary_wild aviary_geometry Eigen3::Eigen)
aviary_test(sim_test
  SOURCES behaviour_test.cc
  DEPS aviary_sim aviary_testing)
