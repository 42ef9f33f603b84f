aviary_library(detect
  SOURCES masks.cc motion_detector.cc detect_recording.cc detection_metrics.cc detection_eval.cc
          segmenter.cc fusion.cc recorded_segmenter.cc held_masks.cc dual_mog2.cc
          binary_morphology.cc
  PUBLIC_DEPS aviary_io aviary_util opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video opencv_dnn TBB::tbb nlohmann_json::nlohmann_json)
aviary_test(detect_test
  SOURCES masks_test.cc motion_detector_test.cc detection_metrics_test.cc detect_recording_test.cc
          detection_eval_test.cc segmenter_test.cc fusion_test.cc motion_video_test.cc
          recorded_segmenter_test.cc held_masks_test.cc dual_mog2_test.cc
          binary_morphology_test.cc
  DEPS aviary_detect aviary_testing opencv_core opencv_imgproc opencv_videoio
       nlohmann_json::nlohmann_json)
# The test ONNX models (made by scripts/make_test_onnx_model.py, checked in) and the script.
target_compile_definitions(detect_test PRIVATE
  AVIARY_DETECT_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/testdata"
  AVIARY_MAKE_TEST_ONNX="${PROJECT_SOURCE_DIR}/scripts/make_test_onnx_model.py")
add_subdirectory(learned)
