aviary_library(sim
  SOURCES scene.cc
  PUBLIC_DEPS aviary_wild aviary_geometry Eigen3::Eigen)
