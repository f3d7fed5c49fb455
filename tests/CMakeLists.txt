find_package(GTest REQUIRED)
include(GoogleTest)
# One ctest entry per test case (the default: failures are named, -R selects cases) or one per test
# executable: the sanitizer runs in CI use the latter, since each process start costs ~0.2 s under ASan.
option(AMRRT_TESTS_PER_CASE "Register every GoogleTest case as its own ctest test" ON)

# Extra compile options of the test files only (not the library they test): the sanitizer runs in
# CI pass -O1, which halves the tests' compile time there while the library keeps -O2.
set(AMRRT_TEST_COMPILE_OPTIONS "" CACHE STRING "Extra compile options for the test executables' own sources")

# The independent drivability oracle, shared by the tests that judge trajectories.
add_library(amrrt_test_oracle STATIC drivability_oracle.cpp)
target_link_libraries(amrrt_test_oracle PUBLIC amrrt PRIVATE amrrt_warnings)
target_compile_options(amrrt_test_oracle PRIVATE ${AMRRT_TEST_COMPILE_OPTIONS})

# A precompiled header of GoogleTest, Eigen and the standard headers the tests use, built once with
# the oracle and reused by every test executable (CI's cold builds parse them ~60 times otherwise).
# Off by default: ccache caches no compile that uses a precompiled header unless its sloppiness
# includes pch_defines,time_macros, and it makes a missing #include of these headers go unnoticed.
option(AMRRT_TEST_PCH "Precompile GoogleTest, Eigen and standard headers once for all tests" OFF)
if(AMRRT_TEST_PCH)
  target_link_libraries(amrrt_test_oracle PRIVATE GTest::gtest)
  target_precompile_headers(amrrt_test_oracle PRIVATE <gtest/gtest.h> <Eigen/Core> <algorithm> <cmath>
    <functional> <limits> <memory> <optional> <random> <stdexcept> <string> <vector>)
endif()

# One GoogleTest executable per test file; AMRRT_TEST_DATA_DIR and AMRRT_SCENES_DIR locate fixtures.
# Optional LABELS <label...> label the discovered tests (ctest -L / -LE); LINK <target...> are
# extra libraries (the tools' support code, the oracle).
function(amrrt_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LABELS;LINK")
  add_executable(${name} ${name}.cpp ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${arg_LINK} amrrt amrrt_io amrrt_svg amrrt_warnings GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${AMRRT_TEST_COMPILE_OPTIONS})
  if(AMRRT_TEST_PCH)
    target_precompile_headers(${name} REUSE_FROM amrrt_test_oracle)
  endif()
  # The library's internal headers (the geometry core's primitives are tested one by one).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE
    AMRRT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  if(NOT AMRRT_TESTS_PER_CASE)
    add_test(NAME ${name} COMMAND ${name})
    if(arg_LABELS)
      set_tests_properties(${name} PROPERTIES LABELS "${arg_LABELS}")
    endif()
  elseif(arg_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${arg_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

amrrt_add_test(test_geometry)
amrrt_add_test(test_scene)
amrrt_add_test(test_scene_io)
amrrt_add_test(test_grid_map)
amrrt_add_test(test_collision_world)
amrrt_add_test(test_grid_layer)
amrrt_add_test(test_obstacle_distance_field)
amrrt_add_test(test_world_update)
amrrt_add_test(test_rounded_polyline)
amrrt_add_test(test_footprint_cover)
amrrt_add_test(test_polygon_decomposition)
amrrt_add_test(test_planar_distance)
amrrt_add_test(test_convex_decomposition)
amrrt_add_test(test_swept_cover)
amrrt_add_test(test_broadphase)
target_link_libraries(test_broadphase PRIVATE fcl)  # the broadphase header holds FCL's tree
amrrt_add_test(test_disk_cells)
target_link_libraries(test_disk_cells PRIVATE fcl)  # disk_cells.hpp includes the broadphase header
amrrt_add_test(test_ompl_validity)
amrrt_add_test(test_reference_shortest_path)
amrrt_add_test(test_guided_dubins_path)
amrrt_add_test(test_guided_dubins_lattice)
amrrt_add_test(test_followed_curve)
amrrt_add_test(test_checked_int)
amrrt_add_test(test_guide_gaps LINK amrrt_test_oracle)
amrrt_add_test(test_svg)
amrrt_add_test(test_scenes LINK amrrt_test_oracle)
amrrt_add_test(test_vehicle_model)
amrrt_add_test(test_voronoi_points)
amrrt_add_test(test_voronoi_circles)
amrrt_add_test(test_manhattan_boundary)
amrrt_add_test(test_potential_sampler)
amrrt_add_test(test_uniform01_stream)
amrrt_add_test(test_amrrt_star)
amrrt_add_test(test_amrrt_star_ompl)
amrrt_add_test(test_amrrt_grid_pairs)
amrrt_add_test(test_amrrt_parent_order)
amrrt_add_test(test_attraction_budget)
amrrt_add_test(test_field_budget)
amrrt_add_test(test_bspline)
amrrt_add_test(test_path_metrics)
amrrt_add_test(test_bspline_optimizer)
amrrt_add_test(test_bspline_optimizer_vehicle)
amrrt_add_test(test_reference_line)
amrrt_add_test(test_st_obstacle_space)
amrrt_add_test(test_st_rrt)
amrrt_add_test(test_dp_speed)
amrrt_add_test(test_speed_profile)
amrrt_add_test(test_speed_scenarios)
amrrt_add_test(test_speed_pipeline)
amrrt_add_test(test_speed_envelope)
amrrt_add_test(test_planner_registry LINK amrrt_app_support)
amrrt_add_test(test_command_line LINK amrrt_app_support)
amrrt_add_test(test_bench_runner LINK amrrt_app_support)
amrrt_add_test(test_st_plot LINK amrrt_app_support)
amrrt_add_test(test_motion_planner LINK amrrt_test_oracle)
amrrt_add_test(test_replanner)
amrrt_add_test(test_replan_around)
amrrt_add_test(test_motion_planner_config)
amrrt_add_test(test_vehicle_planning)
amrrt_add_test(test_steady_state)
amrrt_add_test(test_arc_path)
amrrt_add_test(test_arc_path_check)
amrrt_add_test(test_vehicle_ompl)
amrrt_add_test(test_enum_names)
amrrt_add_test(test_path_tracker)
amrrt_add_test(test_drive LINK amrrt_app_support)
amrrt_add_test(test_vehicle_io)
amrrt_add_test(test_input_error)
amrrt_add_test(test_drivability_oracle LINK amrrt_test_oracle)
# Every scene x 20 seeds through the pipeline, judged by the oracle; 3 seeds under the sanitizers (slow).
# Label `drivable`: issue 12's acceptance check (ctest -L drivable runs it alone).
amrrt_add_test(test_predicted_occupancy)
amrrt_add_test(test_pipeline_drivable LINK amrrt_test_oracle LABELS drivable)
if(AMRRT_SANITIZE)
  target_compile_definitions(test_pipeline_drivable PRIVATE AMRRT_DRIVABLE_SEEDS=3 AMRRT_DRIVABLE_OFFICE_SEEDS=1)
endif()
# The Replanner in closed loop on every scene x 3 seeds, each cycle judged by the oracle; under the
# sanitizers 1 seed of four short drives (a cycle costs ~50x more there).
amrrt_add_test(test_replan_drivable LINK amrrt_test_oracle LABELS drivable)
if(AMRRT_SANITIZE)
  target_compile_definitions(test_replan_drivable PRIVATE AMRRT_REPLAN_SEEDS=1
    AMRRT_REPLAN_SCENES="normal,bug,car_parking,speed_static")
endif()
amrrt_add_test(test_hostile_input)

# The tools' exit statuses and output names, from the built binaries.
if(AMRRT_BUILD_APPS)
  amrrt_add_test(test_tool_exit_codes)
  target_compile_definitions(test_tool_exit_codes PRIVATE
    AMRRT_PLAN_BIN="$<TARGET_FILE:amrrt_plan>" AMRRT_SCENE_BIN="$<TARGET_FILE:amrrt_scene>"
    AMRRT_SPEED_BIN="$<TARGET_FILE:amrrt_speed>" AMRRT_MOTION_BIN="$<TARGET_FILE:amrrt_motion>"
    AMRRT_DRIVE_BIN="$<TARGET_FILE:amrrt_drive>")
  add_dependencies(test_tool_exit_codes amrrt_plan amrrt_scene amrrt_speed amrrt_motion amrrt_drive)
endif()

# amrrt_bench sharded under GNU parallel (two local workers) and merged equals one unsharded sweep
# (scripts/test_bench_parallel.sh; skipped without GNU parallel). About 3 s.
if(AMRRT_BUILD_APPS)
  add_test(NAME test_bench_parallel
           COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/test_bench_parallel.sh $<TARGET_FILE:amrrt_bench>
                   ${CMAKE_CURRENT_BINARY_DIR}/bench_parallel)
  set_tests_properties(test_bench_parallel PROPERTIES SKIP_RETURN_CODE 77)
endif()

# With one ctest entry per executable, ctest -j starts the costliest first (COST, seconds under ASan
# in CI): a clean tree has no timing history, so the file order would start the longest (~75 s) last.
if(NOT AMRRT_TESTS_PER_CASE)
  set_tests_properties(test_pipeline_drivable PROPERTIES COST 75)
  set_tests_properties(test_replanner test_drive test_world_update PROPERTIES COST 35)
  set_tests_properties(test_vehicle_ompl test_polygon_decomposition PROPERTIES COST 25)
  set_tests_properties(test_speed_pipeline test_collision_world test_grid_layer PROPERTIES COST 12)
endif()
