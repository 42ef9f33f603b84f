aviary_library(wild
  SOURCES dataset_files.cc dataset.cc evaluate.cc stats.cc show.cc mot_io.cc mot_metrics.cc
          mot_report.cc
  PUBLIC_DEPS aviary_io Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS tomlplusplus::tomlplusplus opencv_imgproc opencv_videoio)
# Tiny hand-made WILD datasets for the tests of wild and cli.
aviary_library(wild_testing
  SOURCES test_dataset.cc
  PUBLIC_DEPS aviary_wild opencv_core
  PRIVATE_DEPS opencv_videoio)
aviary_test(wild_test
  SOURCES dataset_files_test.cc dataset_test.cc evaluate_test.cc stats_test.cc show_test.cc
          mot_io_test.cc mot_metrics_test.cc
  DEPS aviary_wild aviary_wild_testing aviary_testing)
