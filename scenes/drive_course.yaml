# Drive course (apps/amrrt_drive; the paper's on-site test, Fig. 6-7): a closed rectangular ring road
# of two 3.5 m lanes between the map's outer wall and an inner island, driven counter-clockwise. The
# outer lane is the driving lane, the inner one the adjacent (overtaking) lane; roadworks close the
# adjacent lane on x in [14, 40] m of the south straight, so the ego car must follow the slower car
# there before it can overtake. Corners: the island's corners are cut at 45 degrees (3 m legs) and
# the outer lane's centre turns on a 9 m radius, 1.75 m from the outer wall. The ego is a passenger
# car (rectangle about its centre of gravity); lead_car drives the outer lane at 4 km/h (its waypoints: generated at 1.111 m/s along the lane centre, the arcs in
# 5-degree steps). Goal: on the east straight after the first turn.
name: drive_course
bounds: {min: [0, 0], max: [130, 40]}
robot:
  footprint: {type: rectangle, length: 4.4, width: 1.8, center_offset: [-0.2, 0.0]}
# The ego car for MotionPlanner (amrrt_motion): a kinematic bicycle with the passenger-car preset's
# wheelbase (1.08 + 1.62 m) and steering limit, kappa_max = tan(0.6) / 2.7 = 0.253 1/m.
vehicle: {model: kinematic, wheelbase: 2.7, max_steering: 0.6, speed: 5.0}
planner:
  smoothing: {control_point_spacing: 2.0, influence_distance: 1.0, distance_field_resolution: 0.1}
  speed: {v_max: 8.0, expected_speed: 5.0, a_min: -3.0, a_max: 2.0, omega_max: 0.6, danger_distance: 1.0}
start: {x: 10.0, y: 1.75, heading: 0.0}
goal: {x: 128.25, y: 24.0, heading: 1.5708, tolerance: 0.5}
obstacles:
  - type: polygon
    name: island
    vertices: [[10, 7], [120, 7], [123, 10], [123, 30], [120, 33], [10, 33], [7, 30], [7, 10]]
  - {type: rectangle, center: [27.0, 5.8], length: 26.0, width: 2.4, heading: 0.0, name: roadworks}
dynamic_obstacles:
  - name: lead_car
    footprint: {type: rectangle, length: 4.4, width: 1.8, center_offset: [-0.2, 0.0]}
    trajectory:
      type: waypoints
      points:
        - {t: 0.000, x: 24.000, y: 1.750, heading: 0.0000}
        - {t: 85.725, x: 119.250, y: 1.750, heading: 0.0000}
        - {t: 86.432, x: 120.034, y: 1.784, heading: 0.0873}
        - {t: 87.138, x: 120.813, y: 1.887, heading: 0.1745}
        - {t: 87.845, x: 121.579, y: 2.057, heading: 0.2618}
        - {t: 88.552, x: 122.328, y: 2.293, heading: 0.3491}
        - {t: 89.258, x: 123.054, y: 2.593, heading: 0.4363}
        - {t: 89.965, x: 123.750, y: 2.956, heading: 0.5236}
        - {t: 90.671, x: 124.412, y: 3.378, heading: 0.6109}
        - {t: 91.378, x: 125.035, y: 3.856, heading: 0.6981}
        - {t: 92.085, x: 125.614, y: 4.386, heading: 0.7854}
        - {t: 92.791, x: 126.144, y: 4.965, heading: 0.8727}
        - {t: 93.498, x: 126.622, y: 5.588, heading: 0.9599}
        - {t: 94.205, x: 127.044, y: 6.250, heading: 1.0472}
        - {t: 94.911, x: 127.407, y: 6.946, heading: 1.1345}
        - {t: 95.618, x: 127.707, y: 7.672, heading: 1.2217}
        - {t: 96.325, x: 127.943, y: 8.421, heading: 1.3090}
        - {t: 97.031, x: 128.113, y: 9.187, heading: 1.3963}
        - {t: 97.738, x: 128.216, y: 9.966, heading: 1.4835}
        - {t: 98.444, x: 128.250, y: 10.750, heading: 1.5708}
        - {t: 115.094, x: 128.250, y: 29.250, heading: 1.5708}
        - {t: 115.801, x: 128.216, y: 30.034, heading: 1.6581}
        - {t: 116.508, x: 128.113, y: 30.813, heading: 1.7453}
        - {t: 117.214, x: 127.943, y: 31.579, heading: 1.8326}
        - {t: 117.921, x: 127.707, y: 32.328, heading: 1.9199}
        - {t: 118.628, x: 127.407, y: 33.054, heading: 2.0071}
        - {t: 119.334, x: 127.044, y: 33.750, heading: 2.0944}
        - {t: 120.041, x: 126.622, y: 34.412, heading: 2.1817}
        - {t: 120.747, x: 126.144, y: 35.035, heading: 2.2689}
        - {t: 121.454, x: 125.614, y: 35.614, heading: 2.3562}
        - {t: 122.161, x: 125.035, y: 36.144, heading: 2.4435}
        - {t: 122.867, x: 124.412, y: 36.622, heading: 2.5307}
        - {t: 123.574, x: 123.750, y: 37.044, heading: 2.6180}
        - {t: 124.281, x: 123.054, y: 37.407, heading: 2.7053}
        - {t: 124.987, x: 122.328, y: 37.707, heading: 2.7925}
        - {t: 125.694, x: 121.579, y: 37.943, heading: 2.8798}
        - {t: 126.401, x: 120.813, y: 38.113, heading: 2.9671}
        - {t: 127.107, x: 120.034, y: 38.216, heading: 3.0543}
        - {t: 127.814, x: 119.250, y: 38.250, heading: 3.1416}
        - {t: 181.139, x: 60.000, y: 38.250, heading: 3.1416}
