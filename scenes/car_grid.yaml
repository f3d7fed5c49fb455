# Car in an occupancy-grid map (issue 12): a street block as a ROS map_server map (maps/car_grid.yaml,
# 60 x 50 m at 0.2 m per cell, written by scripts/make_car_grid_map.py). Road A (y in [6, 14] m) and road
# B (y in [34, 42] m) run the map's width, joined by road C (x in [26, 34] m); the four junction corners of
# the blocks between them are kerbs rounded on 4 m. Buildings are occupied near the road and unknown
# inside (unknown is occupied). Four cars are parked along the kerbs. The car starts eastbound on road A
# (right-hand traffic), turns left into road C, left again into road B and stops westbound on B past the
# car parked there. The car: as in car_parking.yaml (4.5 x 1.8 m about the rear axle, kappa_max 0.2534
# 1/m); tests/test_scenes.cpp drives a hand-made Dubins route through it.
name: car_grid
robot:
  footprint: {type: rectangle, length: 4.5, width: 1.8, center_offset: [1.35, 0.0]}
vehicle: {model: kinematic, wheelbase: 2.7, max_steering: 0.6, speed: 5.0}
start: {x: 3.0, y: 9.5, heading: 0.0}
goal: {x: 8.0, y: 39.5, heading: 3.1416, tolerance: 0.5}
planner:
  smoothing: {control_point_spacing: 2.0, influence_distance: 1.0, distance_field_resolution: 0.1}
  speed: {v_max: 8, expected_speed: 5, a_min: -3, a_max: 2, omega_max: 0.5}
map: {type: ros, file: maps/car_grid.yaml}
