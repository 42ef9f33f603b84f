aviary_library(io
  SOURCES recording.cc
  PUBLIC_DEPS aviary_calib
  PRIVATE_DEPS tomlplusplus::tomlplusplus opencv_core opencv_videoio)
aviary_test(io_test
  SOURCES recording_test.cc
  DEPS aviary_io aviary_testing opencv_core opencv_videoio)
