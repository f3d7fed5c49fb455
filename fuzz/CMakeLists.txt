# libFuzzer targets (AMRRT_BUILD_FUZZERS=ON with clang; the top-level CMakeLists.txt then builds the
# library with -fsanitize=fuzzer-no-link,address,undefined). Run by .ci/run; see docs/reliability.md.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "AMRRT_BUILD_FUZZERS needs clang (for example -DCMAKE_CXX_COMPILER=clang++-14)")
endif()

foreach(name fuzz_scene fuzz_ros_map fuzz_movingai fuzz_planner_config fuzz_collision_world)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE amrrt amrrt_io amrrt_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # scratch_dir.hpp
  target_compile_definitions(${name} PRIVATE AMRRT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endforeach()
