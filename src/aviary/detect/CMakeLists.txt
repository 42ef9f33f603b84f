aviary_library(detect
  SOURCES masks.cc motion_detector.cc detect_recording.cc detection_metrics.cc detection_eval.cc
  PUBLIC_DEPS aviary_io aviary_util opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video TBB::tbb nlohmann_json::nlohmann_json)
aviary_test(detect_test
  SOURCES masks_test.cc motion_detector_test.cc detection_metrics_test.cc detect_recording_test.cc
          detection_eval_test.cc
  DEPS aviary_detect aviary_testing opencv_core opencv_imgproc opencv_videoio
       nlohmann_json::nlohmann_json)
add_subdirectory(learned)
