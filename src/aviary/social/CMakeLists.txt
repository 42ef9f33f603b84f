aviary_library(social
  SOURCES interactions.cc networks.cc outputs.cc tracks_input.cc
  PUBLIC_DEPS aviary_util Eigen3::Eigen)
aviary_test(social_test
  SOURCES social_test.cc
  DEPS aviary_social aviary_testing)
