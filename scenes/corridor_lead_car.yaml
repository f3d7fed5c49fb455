# Corridor with a slow lead car (issue 13, the replanning cycle): a 30 x 10 m corridor, its long
# sides the map's walls, read as two 5 m lanes (the right one y in [0, 5] m). The ego is a 4.5 x 1.8 m
# car about its rear axle (as car_parking.yaml, kappa_max 0.2534 1/m), starting in the right lane;
# a lead car of the same size drives that lane at 1 m/s from 7 m ahead of the ego's rear axle.
# apps/amrrt_bench_replan replans this at 10 Hz for 5 s (one 5 s speed horizon per cycle).
name: corridor_lead_car
bounds: {min: [0, 0], max: [30, 10]}
robot:
  footprint: {type: rectangle, length: 4.5, width: 1.8, center_offset: [1.35, 0.0]}
vehicle: {model: kinematic, wheelbase: 2.7, max_steering: 0.6, speed: 5.0}
start: {x: 3.0, y: 2.5, heading: 0.0}
goal: {x: 25.0, y: 2.5, heading: 0.0, tolerance: 0.5}
planner:
  smoothing: {control_point_spacing: 2.0, influence_distance: 1.0, distance_field_resolution: 0.1}
  speed: {v_max: 8, expected_speed: 5, a_min: -3, a_max: 2, omega_max: 0.5}
obstacles: []
dynamic_obstacles:
  - name: lead_car
    footprint: {type: rectangle, length: 4.5, width: 1.8, center_offset: [1.35, 0.0]}
    trajectory: {type: constant_velocity, start_time: 0.0, start: {x: 10.0, y: 2.5, heading: 0.0}, velocity: [1.0, 0.0]}
