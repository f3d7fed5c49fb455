# Three targets, so that a vehicle stack links the planner without file formats or pictures:
#  amrrt      (amrrt::amrrt) geometry, scenes, the three stages and the pipeline, built in code;
#  amrrt_io   (amrrt::io)    scene / ROS map / Moving AI / planner-config files (yaml-cpp, libpng);
#  amrrt_svg  (amrrt::svg)   SVG pictures of scenes, paths and s-t plots.
add_library(amrrt
  scene/scene.cpp
  scene/input_limits.cpp
  scene/collision_world.cpp
  scene/disk_cells.cpp
  scene/obstacle_changes.cpp
  scene/footprint_cover.cpp
  geometry/planar_distance.cpp
  geometry/convex_decomposition.cpp
  geometry/swept_cover.cpp
  geometry/broadphase.cpp
  scene/grid_layer.cpp
  path_planning/ompl_validity.cpp
  path_planning/reference_shortest_path.cpp
  path_planning/reference_grid_search.cpp
  path_planning/manhattan_boundary.cpp
  path_planning/voronoi_points.cpp
  path_planning/potential_params.cpp
  path_planning/potential_sampler.cpp
  path_planning/amrrt_star.cpp
  path_planning/amrrt_star_tree.cpp
  path_planning/amrrt_star_warm_start.cpp
  path_planning/amrrt_star_motion_pool.cpp
  path_planning/prrt_star.cpp
  path_planning/arc_path.cpp
  path_planning/arc_path_check.cpp
  path_planning/guided_dubins_path.cpp
  path_planning/vehicle_planning.cpp
  path_planning/vehicle_ompl.cpp
  path_planning/path_tracker.cpp
  vehicle/vehicle_model.cpp
  vehicle/steady_state.cpp
  path_optimization/path_metrics.cpp
  path_optimization/obstacle_distance_field.cpp
  path_optimization/field_raster.cpp
  path_optimization/control_point_solver.cpp
  path_optimization/bspline_optimizer.cpp
  path_optimization/rounded_polyline.cpp
  speed_planning/reference_line.cpp
  speed_planning/st_obstacle_space.cpp
  speed_planning/speed_profile.cpp
  speed_planning/speed_envelope.cpp
  speed_planning/st_rrt.cpp
  speed_planning/dp_speed.cpp
  speed_planning/speed_scenarios.cpp
  pipeline/motion_planner.cpp
  pipeline/motion_planner_validation.cpp
  pipeline/path_stage.cpp
  pipeline/speed_stage.cpp
  pipeline/followed_curve.cpp
  pipeline/logging.cpp pipeline/replanner.cpp pipeline/replan_paths.cpp pipeline/predicted_occupancy.cpp
  pipeline/replanner_stops.cpp pipeline/replan_around.cpp pipeline/replanner_config.cpp
  pipeline/replanner_cycle.cpp
)
add_library(amrrt::amrrt ALIAS amrrt)
# In a unity build these stay out of the bundles: their file-local kInf and require() have the same
# names and signatures as those of amrrt_star.cpp, guided_dubins_path.cpp and motion_planner_validation.cpp.
set_source_files_properties(path_planning/amrrt_star_tree.cpp path_planning/vehicle_planning.cpp
  pipeline/replanner.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(amrrt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Internal headers (the 2-D geometry core in geometry/) are included as "geometry/....hpp".
target_include_directories(amrrt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(amrrt
  PUBLIC Eigen3::Eigen ompl::ompl
  PRIVATE $<BUILD_INTERFACE:amrrt_warnings> fcl Boost::headers ${NLOPT_LIBRARIES})

add_library(amrrt_io scene/scene_io.cpp scene/scene_checks.cpp scene/grid_map.cpp pipeline/motion_planner_config.cpp)
add_library(amrrt::io ALIAS amrrt_io)
target_link_libraries(amrrt_io PUBLIC amrrt PRIVATE $<BUILD_INTERFACE:amrrt_warnings> yaml-cpp PNG::PNG)

add_library(amrrt_svg visualization/svg.cpp)
add_library(amrrt::svg ALIAS amrrt_svg)
target_link_libraries(amrrt_svg PUBLIC amrrt PRIVATE $<BUILD_INTERFACE:amrrt_warnings>)

foreach(target amrrt amrrt_io amrrt_svg)
  set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  amrrt_optimize_library(${target})
endforeach()
set_target_properties(amrrt_io PROPERTIES EXPORT_NAME io)
set_target_properties(amrrt_svg PROPERTIES EXPORT_NAME svg)
# Square roots inline as one instruction (no errno path; nothing here reads errno): the distance
# loops of the planners' neighbour queries are the hottest in a run.
target_compile_options(amrrt PRIVATE -fno-math-errno)
