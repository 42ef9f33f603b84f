aviary_library(io
  SOURCES recording.cc frame_reader.cc instance_io.cc
  PUBLIC_DEPS aviary_calib opencv_core
  PRIVATE_DEPS tomlplusplus::tomlplusplus opencv_videoio TBB::tbb)
aviary_test(io_test
  SOURCES recording_test.cc frame_reader_test.cc instance_io_test.cc
  DEPS aviary_io aviary_testing opencv_core opencv_videoio)
