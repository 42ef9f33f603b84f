aviary_library(wild
  SOURCES dataset_files.cc
  PUBLIC_DEPS aviary_io Eigen3::Eigen)
aviary_test(wild_test
  SOURCES dataset_files_test.cc
  DEPS aviary_wild aviary_testing)
