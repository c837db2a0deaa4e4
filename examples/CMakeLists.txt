# A program built on an installed Handsight, as a user's project would be:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(handsight_examples LANGUAGES CXX)

find_package(Handsight REQUIRED)

add_executable(print_events print_events.cpp)
target_link_libraries(print_events PRIVATE Handsight::handsight)
