# The planner registry, run/statistics helpers, benchmark runner and reports, command-line parsing,
# the child-process runner and the drive simulation shared by the apps and their tests, compiled
# once (the registry includes most of OMPL's planners; a program that does not use a part does not
# link it in). Built also when only the tests are (they test these parts).
add_library(amrrt_app_support STATIC
  planner_registry.cpp bench_support.cpp bench_runner.cpp bench_report.cpp command_line.cpp child_process.cpp
  st_plot.cpp drive_simulation.cpp)
# The library's internal headers too (support/checked_int.hpp: the one checked double-to-int conversion).
target_include_directories(amrrt_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(amrrt_app_support PUBLIC amrrt amrrt_io amrrt_svg PRIVATE amrrt_warnings nlohmann_json::nlohmann_json)
if(NOT AMRRT_BUILD_APPS)
  return()
endif()

function(amrrt_add_app name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE amrrt_app_support amrrt amrrt_io amrrt_svg amrrt_warnings nlohmann_json::nlohmann_json)
endfunction()

amrrt_add_app(amrrt_scene)
amrrt_add_app(amrrt_plan)
find_package(benchmark REQUIRED)
amrrt_add_app(amrrt_bench bench_paired.cpp)
target_link_libraries(amrrt_bench PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_smoothing)
target_link_libraries(amrrt_bench_smoothing PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_smoothing PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_speed)
amrrt_add_app(amrrt_bench_speed)
target_link_libraries(amrrt_bench_speed PRIVATE fcl benchmark::benchmark)
amrrt_add_app(amrrt_bench_vehicle vehicle_runs.cpp)
target_compile_definitions(amrrt_bench_vehicle PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_motion)
amrrt_add_app(amrrt_drive)
amrrt_add_app(amrrt_bench_pipeline)
target_link_libraries(amrrt_bench_pipeline PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_pipeline PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_replan)
target_link_libraries(amrrt_bench_replan PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_replan PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_scaling)
target_link_libraries(amrrt_bench_scaling PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_scaling PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_world_update)
target_link_libraries(amrrt_bench_world_update PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_world_update PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
