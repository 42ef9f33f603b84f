aviary_library(wild
  SOURCES dataset_files.cc mot_io.cc mot_metrics.cc mot_report.cc
  PUBLIC_DEPS aviary_io Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
aviary_test(wild_test
  SOURCES dataset_files_test.cc mot_io_test.cc mot_metrics_test.cc
  DEPS aviary_wild aviary_testing)
