# aviary_library(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
#   One static library per module, target aviary_<NAME>, includes rooted at src/.
function(aviary_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(aviary_${name} STATIC ${ARG_SOURCES})
  target_include_directories(aviary_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/src)
  target_link_libraries(aviary_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# aviary_test(NAME SOURCES ... DEPS ...)
#   A GoogleTest binary whose tests ctest discovers one by one.
function(aviary_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    AVIARY_SHARED_DATA_DIR="${AVIARY_SHARED_DATA_DIR}"
    AVIARY_CLI_PATH="$<TARGET_FILE:aviary>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
