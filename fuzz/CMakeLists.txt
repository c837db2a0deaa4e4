# libFuzzer targets (make fuzz): one binary per fuzz/*.cpp, built by clang with
# -fsanitize=fuzzer,address,undefined (HANDSIGHT_FUZZ=ON sets the library's flags in the
# top-level CMakeLists.txt). Seed corpora: fuzz/corpus/<target>/.
file(GLOB HANDSIGHT_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/fuzz/*.cpp)
set(HANDSIGHT_FUZZ_TARGETS)
foreach(f ${HANDSIGHT_FUZZ_SOURCES})
  get_filename_component(n ${f} NAME_WE)
  add_executable(fuzz_${n} ${f})
  if(n MATCHES "^studio_")
    target_link_libraries(fuzz_${n} PRIVATE handsight_studio)
  else()
    target_link_libraries(fuzz_${n} PRIVATE handsight)
  endif()
  target_link_options(fuzz_${n} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${n} PRIVATE HANDSIGHT_FUZZ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  list(APPEND HANDSIGHT_FUZZ_TARGETS fuzz_${n})
endforeach()
add_custom_target(fuzzers DEPENDS ${HANDSIGHT_FUZZ_TARGETS})
