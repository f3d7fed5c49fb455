add_library(amrrt
  scene/scene.cpp
  scene/scene_io.cpp
  scene/input_limits.cpp
  scene/grid_map.cpp
  scene/collision_world.cpp
  scene/footprint_cover.cpp
  scene/convex_decomposition.cpp
  scene/planar_distance.cpp
  scene/grid_layer.cpp
  path_planning/ompl_validity.cpp
  path_planning/reference_shortest_path.cpp
  path_planning/reference_grid_search.cpp
  path_planning/voronoi_points.cpp
  path_planning/potential_sampler.cpp
  path_planning/amrrt_star.cpp
  path_planning/arc_path.cpp
  path_planning/guided_dubins_path.cpp
  path_planning/vehicle_planning.cpp
  vehicle/vehicle_model.cpp
  path_optimization/path_metrics.cpp
  path_optimization/obstacle_distance_field.cpp
  path_optimization/control_point_solver.cpp
  path_optimization/bspline_optimizer.cpp
  visualization/svg.cpp
  speed_planning/reference_line.cpp
  speed_planning/st_obstacle_space.cpp
  speed_planning/speed_profile.cpp
  speed_planning/speed_envelope.cpp
  speed_planning/st_rrt.cpp
  speed_planning/dp_speed.cpp
  speed_planning/speed_scenarios.cpp
  pipeline/motion_planner.cpp pipeline/motion_planner_config.cpp
)
add_library(amrrt::amrrt ALIAS amrrt)
target_include_directories(amrrt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(amrrt
  PUBLIC Eigen3::Eigen ompl::ompl
  PRIVATE $<BUILD_INTERFACE:amrrt_warnings> fcl yaml-cpp nlohmann_json::nlohmann_json PNG::PNG
          Boost::headers ${NLOPT_LIBRARIES})
set_target_properties(amrrt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Square roots inline as one instruction (no errno path; nothing here reads errno): the distance
# loops of the planners' neighbour queries are the hottest in a run.
target_compile_options(amrrt PRIVATE -fno-math-errno)
