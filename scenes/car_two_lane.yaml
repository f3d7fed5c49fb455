# Car on a narrow two-lane road (issue 12): two 3.5 m lanes (right-hand traffic) run east along
# y in [1, 8] m, bend 90 degrees left about (25, 23) (kerb radii 22 m outside and 15 m inside; the right
# lane's centre turns on 20.25 m) and run north along x in [40, 47] m. The kerbs are two non-convex
# polygons (arcs in 5-degree chords). Start and goal are in the right lane. A car parked at the south
# kerb and a van parked at the east kerb each take more than half of the right lane, and three cones
# close the outer edge of the right lane in the bend, so the car swerves into the left lane twice and
# turns inside the cones. The car: as in car_parking.yaml (4.5 x 1.8 m about the rear axle, kappa_max
# 0.2534 1/m); tests/test_scenes.cpp drives a hand-made Dubins route through it.
name: car_two_lane
bounds: {min: [0, 0], max: [48, 46]}
robot:
  footprint: {type: rectangle, length: 4.5, width: 1.8, center_offset: [1.35, 0.0]}
vehicle: {model: kinematic, wheelbase: 2.7, max_steering: 0.6, speed: 5.0}
start: {x: 3.0, y: 2.75, heading: 0.0}
goal: {x: 45.25, y: 41.0, heading: 1.5708, tolerance: 0.5}
planner:
  smoothing: {control_point_spacing: 2.0, influence_distance: 1.0, distance_field_resolution: 0.1}
  speed: {v_max: 8, expected_speed: 5, a_min: -3, a_max: 2, omega_max: 0.5}
obstacles:
  - type: polygon
    name: outer_kerb
    vertices: [[0, 0], [48, 0], [48, 46], [47, 46], [47, 23], [46.916, 21.083], [46.666, 19.180], [46.250, 17.306],
               [45.673, 15.476], [44.939, 13.702], [44.053, 12], [43.021, 10.381], [41.853, 8.859], [40.556, 7.444],
               [39.141, 6.147], [37.619, 4.979], [36, 3.947], [34.298, 3.061], [32.524, 2.327], [30.694, 1.750],
               [28.820, 1.334], [26.917, 1.084], [25, 1], [0, 1]]
  - type: polygon
    name: inner_kerb
    vertices: [[0, 8], [25, 8], [26.307, 8.057], [27.605, 8.228], [28.882, 8.511], [30.130, 8.905], [31.339, 9.405],
               [32.500, 10.010], [33.604, 10.713], [34.642, 11.509], [35.607, 12.393], [36.491, 13.358],
               [37.287, 14.396], [37.990, 15.500], [38.595, 16.661], [39.095, 17.870], [39.489, 19.118],
               [39.772, 20.395], [39.943, 21.693], [40, 23], [40, 46], [0, 46]]
  - {type: rectangle, name: parked_car, center: [15.0, 2.0], length: 4.5, width: 1.8, heading: 0.0}
  - {type: rectangle, name: parked_van, center: [46.0, 29.75], length: 5.5, width: 2.0, heading: 1.5708}
  - {type: circle, name: cone_1, center: [38.052, 6.294], radius: 0.25}
  - {type: circle, name: cone_2, center: [39.727, 7.750], radius: 0.25}
  - {type: circle, name: cone_3, center: [41.240, 9.373], radius: 0.25}
