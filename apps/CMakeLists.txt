# The planner registry, run/statistics helpers, command-line parsing and the child-process
# runner shared by the apps, compiled once (the registry includes most of OMPL's planners; an
# app that does not use it does not link it in).
add_library(amrrt_app_support STATIC
  planner_registry.cpp bench_support.cpp command_line.cpp child_process.cpp st_plot.cpp)
target_link_libraries(amrrt_app_support PUBLIC amrrt amrrt_io amrrt_svg PRIVATE amrrt_warnings nlohmann_json::nlohmann_json)

function(amrrt_add_app name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE amrrt_app_support amrrt amrrt_io amrrt_svg amrrt_warnings nlohmann_json::nlohmann_json)
endfunction()

amrrt_add_app(amrrt_scene)
amrrt_add_app(amrrt_plan)
find_package(benchmark REQUIRED)
amrrt_add_app(amrrt_bench bench_runner.cpp bench_report.cpp)
target_link_libraries(amrrt_bench PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_smoothing)
target_link_libraries(amrrt_bench_smoothing PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_smoothing PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_speed)
amrrt_add_app(amrrt_bench_speed)
target_link_libraries(amrrt_bench_speed PRIVATE fcl benchmark::benchmark)
amrrt_add_app(amrrt_bench_vehicle)
target_compile_definitions(amrrt_bench_vehicle PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_motion)
amrrt_add_app(amrrt_drive drive_simulation.cpp)
amrrt_add_app(amrrt_bench_pipeline drive_simulation.cpp)
target_link_libraries(amrrt_bench_pipeline PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_pipeline PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_scaling)
target_link_libraries(amrrt_bench_scaling PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_scaling PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
