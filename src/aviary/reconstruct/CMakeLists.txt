aviary_library(reconstruct
  SOURCES candidates.cc
  PUBLIC_DEPS aviary_detect aviary_geometry aviary_util Eigen3::Eigen)
aviary_test(reconstruct_test
  SOURCES candidates_test.cc
  DEPS aviary_reconstruct aviary_testing)
