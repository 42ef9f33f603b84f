aviary_library(calib
  SOURCES calibration_io.cc camera_builder.cc kalibr.cc anipose.cc opencv_yaml.cc rig_summary.cc
  PUBLIC_DEPS aviary_geometry
  PRIVATE_DEPS yaml-cpp tomlplusplus::tomlplusplus opencv_core)
aviary_test(calib_test
  SOURCES calibration_io_test.cc rig_summary_test.cc
  DEPS aviary_calib aviary_testing)
