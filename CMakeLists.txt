cmake_minimum_required(VERSION 3.25)
project(handsight VERSION 0.1.0 LANGUAGES CXX)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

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
# CI turns this on (.ci/run) so that a new warning fails the build instead of scrolling past.
option(HANDSIGHT_WERROR "Treat compiler warnings as errors" OFF)
if(HANDSIGHT_WERROR)
  add_compile_options(-Werror)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
# make check-sanitize: every target under the sanitizers, in a build folder of its own.
set(HANDSIGHT_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread")
if(HANDSIGHT_SANITIZE)
  add_compile_options(-fsanitize=${HANDSIGHT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all -g1)
  add_link_options(-fsanitize=${HANDSIGHT_SANITIZE})
endif()
# make fuzz: the libFuzzer targets of fuzz/ and the libraries under ASan + UBSan (clang only).
option(HANDSIGHT_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(HANDSIGHT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HANDSIGHT_FUZZ needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # -O1: the library compiles much faster than at -O2 on this 2-core machine, and the parsers
  # are quick either way.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all -g1 -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

# The OpenCV components libhandsight links; HandsightConfig.cmake asks for the same ones.
set(HANDSIGHT_OPENCV_COMPONENTS core imgproc imgcodecs videoio calib3d objdetect features2d ml)
find_package(OpenCV 4 REQUIRED COMPONENTS ${HANDSIGHT_OPENCV_COMPONENTS})
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)
# Output sinks (src/output): TUIO over OSC/UDP, the X11 pointer through XTest, the uinput pointer.
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)
pkg_check_modules(XTST REQUIRED IMPORTED_TARGET xtst)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET libevdev)
# The gestures grammar (src/recognise/grammar.cpp): YAML with line numbers for every error.
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)  # the FileStorage guard reads .gz files as OpenCV does
# Optional: the live Kinect v1 source (kinect:N, src/io/kinect_source.cpp) through libfreenect.
pkg_check_modules(FREENECT QUIET IMPORTED_TARGET libfreenect)
# What an installed libhandsight's users must link as well (HandsightConfig.cmake, handsight.pc).
set(HANDSIGHT_OPTIONAL_PC "")
set(HANDSIGHT_PC_OPTIONAL_REQUIRES "")
set(HANDSIGHT_PC_OPTIONAL_LIBS "")
if(FREENECT_FOUND)
  message(STATUS "Kinect v1 source (kinect:N): in (libfreenect ${FREENECT_VERSION})")
  set(HANDSIGHT_OPTIONAL_PC "\"FREENECT libfreenect\"")
  set(HANDSIGHT_PC_OPTIONAL_REQUIRES " libfreenect")
  set(HANDSIGHT_PC_OPTIONAL_LIBS " -lfreenect_sync")
else()
  message(STATUS "Kinect v1 source (kinect:N): not in (install libfreenect-dev to build it)")
endif()

# One module per folder: src/<module>/**.cpp all go into libhandsight. The modules are the
# folders present in src/, except the programs (cli, studio) and eval, its own library.
set(HANDSIGHT_NOT_IN_LIBRARY cli eval studio)
file(GLOB _src_entries LIST_DIRECTORIES true RELATIVE ${CMAKE_SOURCE_DIR}/src CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/*)
set(HANDSIGHT_MODULES)
foreach(m ${_src_entries})
  if(IS_DIRECTORY ${CMAKE_SOURCE_DIR}/src/${m} AND NOT m IN_LIST HANDSIGHT_NOT_IN_LIBRARY)
    list(APPEND HANDSIGHT_MODULES ${m})
  endif()
endforeach()
set(HANDSIGHT_SOURCES)
foreach(m ${HANDSIGHT_MODULES})
  file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${m}/*.cpp)
  list(APPEND HANDSIGHT_SOURCES ${_s})
endforeach()
add_library(handsight STATIC ${HANDSIGHT_SOURCES})
# The OpenCV targets carry their own include folders, so the installed package names none.
target_include_directories(handsight PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(handsight PUBLIC cxx_std_20)
target_link_libraries(handsight PUBLIC ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  spdlog::spdlog fmt::fmt Threads::Threads PkgConfig::SNDFILE PkgConfig::PORTAUDIO)
# Private: no public header includes them. The library is static, so consumers link them too
# (CMake passes them on as link-only dependencies; an installed package must find them again).
target_link_libraries(handsight PRIVATE PkgConfig::LIBLO PkgConfig::X11 PkgConfig::XTST PkgConfig::LIBEVDEV
  PkgConfig::YAMLCPP PkgConfig::ZLIB)
if(FREENECT_FOUND)
  target_compile_definitions(handsight PRIVATE HANDSIGHT_HAVE_FREENECT=1)
  # freenect_sync lives in its own library beside libfreenect (no .pc of its own).
  target_link_libraries(handsight PRIVATE PkgConfig::FREENECT freenect_sync)
endif()
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/paths.cpp PROPERTIES
  COMPILE_DEFINITIONS "HANDSIGHT_BUILD_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
# GCC's -O2 vectorises only loops that need no run-time checks; the row-sum loops of the box
# downsampler need them (measured 0.64 -> 0.17 ms per 640x480 frame with the dynamic model).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/downsample.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
  # The same for the gestures database query (7,000 profiles x 42 samples) and LCFC's search.
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/apps/gestures/model.cpp ${CMAKE_SOURCE_DIR}/src/recognise/lcfc.cpp
    PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
  # The glove library's one-pass leave-one-out query: its selects (a colour-less side adds
  # pi^2) are if-converted only when float compares may not trap (nothing here enables FP
  # exceptions). 0.136 -> 0.08 ms per match on sim:glove identifiers.
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/recognise/pose_library.cpp
    PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic;-fno-trapping-math")
  # The glove's per-frame path at 1/4 resolution: short rows of unknown length (a cell of the
  # background model, the pan search's grid).
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/segment/background.cpp ${CMAKE_SOURCE_DIR}/src/apps/glove/tracker.cpp
    ${CMAKE_SOURCE_DIR}/src/apps/glove/detect.cpp ${CMAKE_SOURCE_DIR}/src/segment/palette.cpp
    PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()

# Faithful re-implementations of the seeds' algorithms: for tests and benchmarks only.
file(GLOB REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/reference/*.cpp)
add_library(handsight_reference STATIC ${REFERENCE_SOURCES} ${CMAKE_SOURCE_DIR}/reference/reference.cpp)
target_include_directories(handsight_reference PUBLIC ${CMAKE_SOURCE_DIR}/reference)
target_link_libraries(handsight_reference PUBLIC handsight)

# Evaluations, side-by-side benches, the demo report and simulator tooling behind `handsight
# eval|bench|demo` and the glove library commands: a library of its own above the apps, the
# one place that may link reference/. Not installed.
file(GLOB_RECURSE EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/eval/*.cpp)
add_library(handsight_eval STATIC ${EVAL_SOURCES})
target_link_libraries(handsight_eval PUBLIC handsight handsight_reference)

# The studio (src/studio): the HTTP/WebSocket server over the apps, a library of its own so its
# tests link it without the program. Boost.Beast/Asio are header-only (Debian's libboost-dev).
find_package(Boost 1.74 REQUIRED)
file(GLOB_RECURSE STUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/studio/*.cpp)
add_library(handsight_studio STATIC ${STUDIO_SOURCES})
target_link_libraries(handsight_studio PUBLIC handsight handsight_eval Boost::headers)
target_compile_definitions(handsight_studio PUBLIC BOOST_ASIO_NO_DEPRECATED)

file(GLOB_RECURSE CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(handsight_cli ${CLI_SOURCES})
set_target_properties(handsight_cli PROPERTIES OUTPUT_NAME handsight)
# highgui only for the program: `calibrate corners` shows its crosshairs full-screen.
find_package(OpenCV 4 REQUIRED COMPONENTS highgui)
target_link_libraries(handsight_cli PRIVATE handsight handsight_eval handsight_studio opencv_highgui)

# Install: the public headers, libhandsight, the program, the data files, a CMake package
# (find_package(Handsight) -> Handsight::handsight) and handsight.pc. examples/ builds against
# it and the `install` test checks both (tests/install/check_install.cmake).
set(HANDSIGHT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Handsight)
set(HANDSIGHT_DATA_DIR ${CMAKE_INSTALL_DATADIR}/handsight)
# The studio's headers stay out: it is part of the program, not of libhandsight.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/handsight DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  PATTERN studio EXCLUDE)
install(TARGETS handsight EXPORT HandsightTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS handsight_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# config/glove/... lands in share/handsight/config/glove/...: HANDSIGHT_DATA=<prefix>/share/handsight.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/config DESTINATION ${HANDSIGHT_DATA_DIR})
# The studio's pages with three.js beside them: <prefix>/share/handsight/studio/web, where the
# installed program looks (src/studio/static_files.cpp).
install(DIRECTORY ${CMAKE_BINARY_DIR}/studio/web DESTINATION ${HANDSIGHT_DATA_DIR}/studio OPTIONAL)
install(EXPORT HandsightTargets NAMESPACE Handsight:: DESTINATION ${HANDSIGHT_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/HandsightConfig.cmake.in
  ${CMAKE_BINARY_DIR}/HandsightConfig.cmake INSTALL_DESTINATION ${HANDSIGHT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/HandsightConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/HandsightConfig.cmake ${CMAKE_BINARY_DIR}/HandsightConfigVersion.cmake
  DESTINATION ${HANDSIGHT_CMAKE_DIR})
# handsight.pc finds its prefix from its own folder, so `cmake --install --prefix P` works.
file(RELATIVE_PATH HANDSIGHT_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" HANDSIGHT_PC_TO_PREFIX "${HANDSIGHT_PC_TO_PREFIX}")
configure_file(${CMAKE_SOURCE_DIR}/cmake/handsight.pc.in ${CMAKE_BINARY_DIR}/handsight.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/handsight.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Tests: one GoogleTest binary per module folder in tests/ (tests/<module>/*.cpp).
enable_testing()
include(GoogleTest)
file(GLOB TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*)
add_library(handsight_test_support STATIC ${CMAKE_SOURCE_DIR}/tests/support/cli_path.cpp
  ${CMAKE_SOURCE_DIR}/tests/support/source_dir.cpp ${CMAKE_SOURCE_DIR}/tests/support/run_cli.cpp
  ${CMAKE_SOURCE_DIR}/tests/support/local_socket.cpp ${CMAKE_SOURCE_DIR}/tests/support/temp_dir.cpp)
target_include_directories(handsight_test_support PUBLIC ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(handsight_test_support PRIVATE HANDSIGHT_CLI_PATH="$<TARGET_FILE:handsight_cli>"
  HANDSIGHT_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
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

# tests/install: install into a scratch prefix, build and run examples/ against it.
add_test(NAME install COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
  -DWORK_DIR=${CMAKE_BINARY_DIR}/install-test -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
  -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -P ${CMAKE_SOURCE_DIR}/tests/install/check_install.cmake)
set_tests_properties(install PROPERTIES LABELS install TIMEOUT 600)

# The output tests talk to the devices themselves: an OSC decoder, XQueryPointer, libevdev.
if(TARGET test_output)
  target_link_libraries(test_output PRIVATE PkgConfig::LIBLO PkgConfig::X11 PkgConfig::XTST PkgConfig::LIBEVDEV)
endif()
# The desk's end-to-end test decodes its TUIO bundles and reads the X pointer back.
if(TARGET test_desk)
  target_link_libraries(test_desk PRIVATE PkgConfig::LIBLO PkgConfig::X11)
endif()

# Google Benchmark kernels: one binary per bench/*.cpp.
# The sanitizer builds leave them out (make check-sanitize).
option(HANDSIGHT_BENCHES "Build the Google Benchmark kernels" ON)
if(HANDSIGHT_BENCHES)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  foreach(b ${BENCH_SOURCES})
    get_filename_component(n ${b} NAME_WE)
    add_executable(bench_${n} ${b})
    target_link_libraries(bench_${n} PRIVATE handsight handsight_eval handsight_reference benchmark::benchmark)
  endforeach()
endif()

# Node packages the tests parse outputs with (tests/mocap/node: three.js's BVHLoader), installed
# into the build folder from the lock file by `npm ci` at build time; the tests never download.
find_program(HANDSIGHT_NODE node)
find_program(HANDSIGHT_NPM npm)
set(HANDSIGHT_NODE_DIR ${CMAKE_BINARY_DIR}/node)
if(HANDSIGHT_NODE AND HANDSIGHT_NPM)
  set(_node_src ${CMAKE_SOURCE_DIR}/tests/mocap/node)
  add_custom_command(OUTPUT ${HANDSIGHT_NODE_DIR}/node_modules/three/package.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HANDSIGHT_NODE_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy ${_node_src}/package.json ${_node_src}/package-lock.json ${HANDSIGHT_NODE_DIR}
    COMMAND ${HANDSIGHT_NPM} ci --prefix ${HANDSIGHT_NODE_DIR} --ignore-scripts --no-audit --no-fund
    DEPENDS ${_node_src}/package.json ${_node_src}/package-lock.json
    COMMENT "npm ci: three.js for the BVH test" VERBATIM)
  add_custom_command(OUTPUT ${HANDSIGHT_NODE_DIR}/bvh_check.mjs
    COMMAND ${CMAKE_COMMAND} -E copy ${_node_src}/bvh_check.mjs ${HANDSIGHT_NODE_DIR}/bvh_check.mjs
    DEPENDS ${_node_src}/bvh_check.mjs ${HANDSIGHT_NODE_DIR}/node_modules/three/package.json VERBATIM)
  add_custom_target(handsight_node_packages ALL DEPENDS ${HANDSIGHT_NODE_DIR}/node_modules/three/package.json
    ${HANDSIGHT_NODE_DIR}/bvh_check.mjs)
  if(TARGET test_mocap)
    add_dependencies(test_mocap handsight_node_packages)
  endif()
endif()

# The studio's page folder in the build tree (build/studio/web, found beside the program):
# studio/web as it is, plus three.js from the npm package the build installed (no CDN).
set(HANDSIGHT_WEB_DIR ${CMAKE_BINARY_DIR}/studio/web)
file(GLOB_RECURSE _web_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/studio/web/*)
set(_web_outputs ${HANDSIGHT_WEB_DIR}/index.html)
set(_web_commands COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_SOURCE_DIR}/studio/web ${HANDSIGHT_WEB_DIR})
set(_web_depends ${_web_files})
if(TARGET handsight_node_packages)
  list(APPEND _web_commands COMMAND ${CMAKE_COMMAND} -E copy
    ${HANDSIGHT_NODE_DIR}/node_modules/three/build/three.module.js ${HANDSIGHT_WEB_DIR}/vendor/three.module.js)
  list(APPEND _web_depends ${HANDSIGHT_NODE_DIR}/node_modules/three/package.json)
endif()
add_custom_command(OUTPUT ${HANDSIGHT_WEB_DIR}/.stamp ${_web_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HANDSIGHT_WEB_DIR}/vendor
  ${_web_commands}
  COMMAND ${CMAKE_COMMAND} -E touch ${HANDSIGHT_WEB_DIR}/.stamp
  DEPENDS ${_web_depends} COMMENT "studio pages -> build/studio/web" VERBATIM)
add_custom_target(handsight_studio_web ALL DEPENDS ${HANDSIGHT_WEB_DIR}/.stamp)
add_dependencies(handsight_cli handsight_studio_web)
if(TARGET test_studio)
  target_link_libraries(test_studio PRIVATE handsight_studio)
endif()

# The studio in a real browser (tests/e2e/browser): Debian's chromium driven by playwright-core
# (installed above from the lock file), against `handsight studio` on sim: sources. Screenshots
# of every page go to build/artefacts/studio/.
find_program(HANDSIGHT_CHROMIUM NAMES chromium chromium-browser)
if(HANDSIGHT_NODE AND HANDSIGHT_NPM AND HANDSIGHT_CHROMIUM)
  add_custom_command(OUTPUT ${HANDSIGHT_NODE_DIR}/studio_browser_test.mjs
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/tests/e2e/browser/studio_browser_test.mjs
      ${HANDSIGHT_NODE_DIR}/studio_browser_test.mjs
    DEPENDS ${CMAKE_SOURCE_DIR}/tests/e2e/browser/studio_browser_test.mjs
      ${HANDSIGHT_NODE_DIR}/node_modules/three/package.json VERBATIM)
  add_custom_target(handsight_studio_browser_test ALL DEPENDS ${HANDSIGHT_NODE_DIR}/studio_browser_test.mjs)
  add_test(NAME studio_browser COMMAND ${HANDSIGHT_NODE} ${HANDSIGHT_NODE_DIR}/studio_browser_test.mjs
    --handsight $<TARGET_FILE:handsight_cli> --chromium ${HANDSIGHT_CHROMIUM}
    --artefacts ${CMAKE_BINARY_DIR}/artefacts/studio --work ${CMAKE_BINARY_DIR}/studio-e2e)
  set_tests_properties(studio_browser PROPERTIES LABELS "e2e;studio;browser" TIMEOUT 300)
else()
  message(STATUS "studio browser test: off (needs node, npm and chromium)")
endif()

if(HANDSIGHT_FUZZ)
  add_subdirectory(fuzz)
endif()
