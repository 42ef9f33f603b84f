# The learned segmenter: the only library that compiles libtorch's headers (two translation
# units: learned_segmenter.cc and training.cc). Its public headers name no libtorch type.
aviary_library(detect_learned
  SOURCES learned_segmenter.cc training.cc training_data.cc instances.cc
  PUBLIC_DEPS aviary_detect aviary_io aviary_util opencv_core
  PRIVATE_DEPS torch opencv_imgproc opencv_imgcodecs TBB::tbb nlohmann_json::nlohmann_json
               spdlog::spdlog)
aviary_test(detect_learned_test
  SOURCES learned_segmenter_test.cc training_data_test.cc
  DEPS aviary_detect_learned aviary_testing opencv_core opencv_imgproc opencv_imgcodecs
       nlohmann_json::nlohmann_json)
