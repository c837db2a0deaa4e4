cmake_minimum_required(VERSION 3.25)
project(handsight VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d objdetect features2d ml)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)

# One module per folder: src/<module>/*.cpp all go into libhandsight.
set(HANDSIGHT_MODULES core io sim segment blobs geometry track recognise output apps)
set(HANDSIGHT_SOURCES)
foreach(m ${HANDSIGHT_MODULES})
  file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${m}/*.cpp)
  list(APPEND HANDSIGHT_SOURCES ${_s})
endforeach()
add_library(handsight STATIC ${HANDSIGHT_SOURCES})
target_include_directories(handsight PUBLIC ${CMAKE_SOURCE_DIR}/include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(handsight PUBLIC ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  spdlog::spdlog fmt::fmt Threads::Threads PkgConfig::SNDFILE PkgConfig::PORTAUDIO)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/paths.cpp PROPERTIES
  COMPILE_DEFINITIONS "HANDSIGHT_BUILD_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
# GCC's -O2 vectorises only loops that need no run-time checks; the row-sum loops of the box
# downsampler need them (measured 0.64 -> 0.17 ms per 640x480 frame with the dynamic model).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/downsample.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()

# Faithful re-implementations of the seeds' algorithms: for tests and benchmarks only.
file(GLOB REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/reference/*.cpp)
add_library(handsight_reference STATIC ${REFERENCE_SOURCES} ${CMAKE_SOURCE_DIR}/reference/reference.cpp)
target_include_directories(handsight_reference PUBLIC ${CMAKE_SOURCE_DIR}/reference)
target_link_libraries(handsight_reference PUBLIC handsight)

# Evaluations, side-by-side benches and simulator tooling behind `handsight eval|bench` and
# the glove library commands: a library of its own, the one place that may link reference/.
file(GLOB_RECURSE EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/eval/*.cpp)
add_library(handsight_eval STATIC ${EVAL_SOURCES})
target_link_libraries(handsight_eval PUBLIC handsight handsight_reference)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(handsight_cli ${CLI_SOURCES})
set_target_properties(handsight_cli PROPERTIES OUTPUT_NAME handsight)
target_link_libraries(handsight_cli PRIVATE handsight handsight_eval)

# Tests: one GoogleTest binary per module folder in tests/ (tests/<module>/*.cpp).
enable_testing()
include(GoogleTest)
file(GLOB TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*)
add_library(handsight_test_support STATIC ${CMAKE_SOURCE_DIR}/tests/support/cli_path.cpp)
target_compile_definitions(handsight_test_support PRIVATE HANDSIGHT_CLI_PATH="$<TARGET_FILE:handsight_cli>")
foreach(d ${TEST_DIRS})
  get_filename_component(m ${d} NAME)
  if(IS_DIRECTORY ${d} AND NOT m STREQUAL "support")
    file(GLOB _t CONFIGURE_DEPENDS ${d}/*.cpp)
    if(_t)
      add_executable(test_${m} ${_t})
      target_link_libraries(test_${m} PRIVATE handsight handsight_eval handsight_reference handsight_test_support
        GTest::gtest GTest::gtest_main GTest::gmock)
      target_compile_definitions(test_${m} PRIVATE "HANDSIGHT_CLI=handsight_test_cli_path()")
      target_compile_options(test_${m} PRIVATE -include ${CMAKE_SOURCE_DIR}/tests/support/cli_path.hpp)
      add_dependencies(test_${m} handsight_cli)
      gtest_discover_tests(test_${m} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${m})
    endif()
  endif()
endforeach()

# Google Benchmark kernels: one binary per bench/*.cpp.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
foreach(b ${BENCH_SOURCES})
  get_filename_component(n ${b} NAME_WE)
  add_executable(bench_${n} ${b})
  target_link_libraries(bench_${n} PRIVATE handsight handsight_eval handsight_reference benchmark::benchmark)
endforeach()
