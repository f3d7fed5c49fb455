find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per test file; AMRRT_TEST_DATA_DIR and AMRRT_SCENES_DIR locate fixtures.
function(amrrt_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE amrrt amrrt_warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    AMRRT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

amrrt_add_test(test_geometry)
amrrt_add_test(test_scene)
amrrt_add_test(test_scene_io)
amrrt_add_test(test_grid_map)
amrrt_add_test(test_collision_world)
amrrt_add_test(test_ompl_validity)
amrrt_add_test(test_reference_shortest_path)
amrrt_add_test(test_svg)
amrrt_add_test(test_scenes)
