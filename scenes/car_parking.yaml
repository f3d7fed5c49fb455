# Car parking (issue 12): a passenger car drives forward into a free bay of a parking lot. Two rows of
# perpendicular bays 2.75 m wide and 5 m deep (x in [6, 39] m) face a 7 m aisle (y in [5, 12] m); every
# bay is taken but the south row's seventh (x in [22.5, 25.25] m), whose east neighbour is a city car
# (3.6 x 1.6 m). The car enters the aisle from the west end and must arrive nose first in the free bay,
# heading south (the goal heading is the parking pose); it cannot reverse. (With a 4.5 m car in the city
# car's place, the best route of the family below keeps under 8 cm.) tests/test_scenes.cpp drives a
# hand-made Dubins route in (swing to the north side of the aisle, one right turn at the minimum radius,
# straight in) with 0.3 m of clearance (at the goal, to the wall). The car: 4.5 x
# 1.8 m, reference point the rear axle (0.9 m rear overhang, 2.7 m wheelbase, 0.9 m front overhang),
# steering limit 0.6 rad: kappa_max = tan(0.6) / 2.7 = 0.2534 1/m, turning radius 3.95 m.
name: car_parking
bounds: {min: [0, 0], max: [42, 17.5]}
robot:
  footprint: {type: rectangle, length: 4.5, width: 1.8, center_offset: [1.35, 0.0]}
vehicle: {model: kinematic, wheelbase: 2.7, max_steering: 0.6, speed: 2.0}
start: {x: 3.0, y: 8.5, heading: 0.0}
goal: {x: 23.875, y: 3.9, heading: -1.5708, tolerance: 0.5, heading_constrained: true}
planner:
  smoothing: {control_point_spacing: 2.0, influence_distance: 1.0, distance_field_resolution: 0.1}
  speed: {v_max: 8, expected_speed: 5, a_min: -3, a_max: 2, omega_max: 0.5}
obstacles:
  - {type: rectangle, name: parked_s0, center: [7.475, 2.600], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s1, center: [10.005, 2.560], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s2, center: [12.925, 2.660], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s3, center: [15.625, 2.600], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s4, center: [18.295, 2.550], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s5, center: [21.245, 2.635], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: city_car_s7, center: [26.625, 2.200], length: 3.6, width: 1.6, heading: 1.5708}
  - {type: rectangle, name: parked_s8, center: [29.445, 2.570], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s9, center: [32.075, 2.650], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s10, center: [34.975, 2.540], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_s11, center: [37.565, 2.625], length: 4.5, width: 1.8, heading: 1.5708}
  - {type: rectangle, name: parked_n0, center: [7.275, 14.590], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n1, center: [10.245, 14.650], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n2, center: [12.825, 14.700], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n3, center: [15.625, 14.615], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n4, center: [18.455, 14.675], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n5, center: [21.005, 14.600], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n6, center: [23.875, 14.680], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n7, center: [26.725, 14.600], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n8, center: [29.305, 14.710], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: van_n9, center: [32.125, 14.700], length: 5.2, width: 2.0, heading: -1.5708}
  - {type: rectangle, name: parked_n10, center: [34.775, 14.650], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: rectangle, name: parked_n11, center: [37.685, 14.690], length: 4.5, width: 1.8, heading: -1.5708}
  - {type: circle, name: pillar_w, center: [4.0, 16.0], radius: 0.4}
  - {type: circle, name: pillar_e, center: [40.5, 16.0], radius: 0.4}
  - {type: rectangle, name: trolley_shelter, center: [41.0, 8.5], length: 2.0, width: 5.0, heading: 0.0}
