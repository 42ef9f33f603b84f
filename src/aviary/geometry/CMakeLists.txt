aviary_library(geometry
  SOURCES camera.cc rig.cc epipolar.cc triangulation.cc synthetic_rig.cc
  PUBLIC_DEPS aviary_util Eigen3::Eigen)
aviary_test(geometry_test
  SOURCES camera_test.cc epipolar_test.cc triangulation_test.cc rig_test.cc
  DEPS aviary_geometry aviary_testing opencv_calib3d)
