aviary_library(track
  SOURCES tracklets.cc tracker.cc oracle.cc tracks_io.cc departures.cc
  PUBLIC_DEPS aviary_reconstruct aviary_util Eigen3::Eigen)
aviary_test(track_test
  SOURCES track_test.cc tracks_io_test.cc departures_test.cc
  DEPS aviary_track aviary_testing)
