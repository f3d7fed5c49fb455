function(amrrt_add_app name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE amrrt amrrt_warnings nlohmann_json::nlohmann_json)
endfunction()

amrrt_add_app(amrrt_scene)

# The planner registry and run/statistics helpers shared by amrrt_plan and amrrt_bench,
# compiled once (the registry includes most of OMPL's planners).
add_library(amrrt_app_support STATIC planner_registry.cpp bench_support.cpp)
target_link_libraries(amrrt_app_support PUBLIC amrrt PRIVATE amrrt_warnings nlohmann_json::nlohmann_json)
amrrt_add_app(amrrt_plan)
target_link_libraries(amrrt_plan PRIVATE amrrt_app_support)
find_package(benchmark REQUIRED)
amrrt_add_app(amrrt_bench)
target_link_libraries(amrrt_bench PRIVATE amrrt_app_support benchmark::benchmark)
target_compile_definitions(amrrt_bench PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_bench_smoothing)
target_link_libraries(amrrt_bench_smoothing PRIVATE benchmark::benchmark)
target_compile_definitions(amrrt_bench_smoothing PRIVATE AMRRT_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
amrrt_add_app(amrrt_speed)
amrrt_add_app(amrrt_bench_speed)
target_link_libraries(amrrt_bench_speed PRIVATE fcl benchmark::benchmark)
