aviary_library(geometry
  SOURCES camera.cc rig.cc epipolar.cc triangulation.cc synthetic_rig.cc occluders.cc
  PUBLIC_DEPS aviary_util Eigen3::Eigen
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
aviary_test(geometry_test
  SOURCES camera_test.cc epipolar_test.cc triangulation_test.cc rig_test.cc occluders_test.cc
  DEPS aviary_geometry aviary_testing opencv_calib3d)
