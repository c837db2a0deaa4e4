# The `install` test (cmake -P; registered in CMakeLists.txt): installs the build into a
# fresh prefix, builds examples/ against it as a user's project would (find_package, and
# again with pkg-config alone), runs print_events and checks it printed JSON event lines.
#   -DBUILD_DIR=<build tree>  -DSOURCE_DIR=<checkout>  -DWORK_DIR=<scratch folder, emptied>
#   -DGENERATOR=<CMake generator>  -DCXX=<C++ compiler>  [-DLAUNCHER=<ccache>]
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_install.cmake: pass -D${v}=...")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)

# Runs a command; stops the test with its output when it fails. Output in ${out_var}.
function(run out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

# print_events must have printed at least one event line, and every line must be an event.
function(check_events label output)
  string(REGEX REPLACE "\n$" "" output "${output}")
  if(output STREQUAL "")
    message(FATAL_ERROR "${label}: print_events printed nothing")
  endif()
  string(REPLACE "\n" ";" lines "${output}")
  list(LENGTH lines n)
  foreach(line IN LISTS lines)
    string(JSON type ERROR_VARIABLE bad GET "${line}" type)
    if(bad)
      message(FATAL_ERROR "${label}: not a JSON event line: ${line}\n(${bad})")
    endif()
  endforeach()
  list(GET lines 0 first)
  string(JSON first_type GET "${first}" type)
  if(NOT first_type STREQUAL "frame")
    message(FATAL_ERROR "${label}: expected `frame` events from the view app, got: ${first}")
  endif()
  message(STATUS "${label}: ${n} event lines, e.g. ${first}")
endfunction()

# The library and program are current (a no-op after `make build`; ctest alone after an edit).
run(_ ${CMAKE_COMMAND} --build ${BUILD_DIR} --target handsight handsight_cli)

file(REMOVE_RECURSE ${WORK_DIR})
run(_ ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f include/handsight/core/app.hpp include/handsight/sim/sim_source.hpp bin/handsight
    share/handsight/config/glove/sim_palette.yaml share/handsight/studio/web/index.html)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
file(GLOB_RECURSE lib LIST_DIRECTORIES false ${prefix}/*/libhandsight.a)
file(GLOB_RECURSE config LIST_DIRECTORIES false ${prefix}/*/HandsightConfig.cmake)
file(GLOB_RECURSE pc LIST_DIRECTORIES false ${prefix}/*/handsight.pc)
foreach(v lib config pc)
  if(NOT ${v})
    message(FATAL_ERROR "not installed: ${v} (libhandsight.a / HandsightConfig.cmake / handsight.pc)")
  endif()
endforeach()
# The installed package must not point back into the checkout or the build tree.
file(GLOB exported ${prefix}/*/cmake/Handsight/*.cmake)
foreach(f ${exported} ${pc})
  file(READ ${f} text)
  foreach(tree ${SOURCE_DIR} ${BUILD_DIR})
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}: the installed package is not self-contained")
    endif()
  endforeach()
endforeach()

# 1. CMake: find_package(Handsight) + Handsight::handsight.
set(launcher)
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run(_ ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples -B ${build} -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
  -DCMAKE_CXX_COMPILER=${CXX} ${launcher} -DCMAKE_PREFIX_PATH=${prefix})
run(_ ${CMAKE_COMMAND} --build ${build})
run(events ${build}/print_events)
check_events("find_package(Handsight)" "${events}")

# 2. pkg-config: `pkg-config --cflags --libs handsight` is all a Makefile needs.
find_program(PKG_CONFIG pkg-config REQUIRED)
get_filename_component(pc_dir ${pc} DIRECTORY)
set(ENV{PKG_CONFIG_PATH} ${pc_dir})
run(flags ${PKG_CONFIG} --cflags --libs handsight)
string(STRIP "${flags}" flags)
message(STATUS "pkg-config --cflags --libs handsight: ${flags}")
separate_arguments(flags UNIX_COMMAND "${flags}")
run(_ ${LAUNCHER} ${CXX} -O1 ${SOURCE_DIR}/examples/print_events.cpp -o ${build}/print_events_pc ${flags})
run(events ${build}/print_events_pc)
check_events("pkg-config handsight" "${events}")
