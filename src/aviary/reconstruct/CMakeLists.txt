aviary_library(reconstruct
  SOURCES candidates.cc dbscan.cc view_pixels.cc pointcloud.cc mask_consistency.cc stereo.cc reconstructor.cc
          truth_detections.cc candidate_eval.cc
  PUBLIC_DEPS aviary_detect aviary_io aviary_geometry aviary_util Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
aviary_test(reconstruct_test
  SOURCES candidates_test.cc dbscan_test.cc mask_consistency_test.cc reconstructor_test.cc
  DEPS aviary_reconstruct aviary_testing opencv_core)
# DBSCAN's distances must round as scikit-learn's do (no fused multiply-add): dbscan.cc.
set_source_files_properties(dbscan.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
