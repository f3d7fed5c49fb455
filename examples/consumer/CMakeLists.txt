# A downstream project: builds against an installed amrrt through find_package, with the warnings a
# vehicle stack would use (CI builds it against a shared and a static install).
cmake_minimum_required(VERSION 3.16)
project(amrrt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)
find_package(amrrt 0.1 REQUIRED COMPONENTS io)
# Reads a scene file: the planner and the file formats.
add_executable(amrrt_consumer main.cpp)
target_link_libraries(amrrt_consumer PRIVATE amrrt::amrrt amrrt::io)
# Builds its scene in code: the planner only (no yaml-cpp, no libpng).
add_executable(amrrt_core_consumer core_main.cpp)
target_link_libraries(amrrt_core_consumer PRIVATE amrrt::amrrt)
# The README's 10 Hz replanning loop.
add_executable(amrrt_replan_consumer replan_main.cpp)
target_link_libraries(amrrt_replan_consumer PRIVATE amrrt::amrrt amrrt::io)
