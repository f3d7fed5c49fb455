# Cluttered 12 x 12 m scene: 35 obstacles of mixed kinds, placed once by a seeded
# rejection sampler (seed 7; obstacles at least 0.7 m apart, bounding circles 0.6 m from
# the map edge, 0.5 m from the start and goal footprints) and then frozen here.
name: obstacle
bounds: {min: [0, 0], max: [12, 12]}
robot:
  footprint: {type: disk, radius: 0.2}
start: {x: 1.0, y: 1.0, heading: 0.7854}
goal: {x: 11.0, y: 11.0, heading: 0.7854, tolerance: 0.05}
obstacles:
  - {type: rectangle, center: [8.889, 2.35], length: 1.737, width: 0.497, heading: 0.152, name: box_00}
  - {type: polygon, vertices: [[3.038, 9.358], [2.538, 9.178], [2.285, 8.758], [3.161, 7.842], [3.708, 8.241]], name: poly_01}
  - {type: circle, center: [6.244, 9.632], radius: 0.558, name: disk_02}
  - {type: rectangle, center: [4.718, 2.355], length: 1.793, width: 0.502, heading: 1.323, name: box_03}
  - {type: rectangle, center: [1.205, 4.323], length: 0.623, width: 0.577, heading: 1.384, name: box_04}
  - {type: polygon, vertices: [[5.981, 8.37], [5.319, 8.183], [5.15, 7.769], [5.759, 7.095], [6.444, 7.646]], name: poly_05}
  - {type: polygon, vertices: [[2.663, 5.845], [2.185, 6.117], [2.028, 5.403], [2.284, 5.317], [2.64, 5.542]], name: poly_06}
  - {type: rectangle, center: [7.493, 5.084], length: 0.938, width: 0.428, heading: 2.321, name: box_07}
  - {type: polygon, vertices: [[3.65, 3.81], [3.304, 4.223], [2.788, 4.081], [3.144, 3.25], [3.499, 3.386]], name: poly_08}
  - {type: polygon, vertices: [[5.093, 6.143], [4.772, 6.363], [4.323, 6.13], [4.449, 5.581], [5.039, 5.641]], name: poly_09}
  - {type: polygon, vertices: [[3.31, 2.103], [2.773, 2.64], [2.158, 2.46], [1.951, 1.917], [2.109, 1.525], [2.981, 1.371]], name: poly_10}
  - {type: rectangle, center: [6.48, 2.136], length: 0.737, width: 0.39, heading: 2.796, name: box_11}
  - {type: circle, center: [10.436, 6.146], radius: 0.582, name: disk_12}
  - {type: circle, center: [1.345, 8.051], radius: 0.321, name: disk_13}
  - {type: polygon, vertices: [[7.144, 3.562], [6.673, 3.755], [6.453, 3.61], [6.365, 3.302], [7.106, 3.083]], name: poly_14}
  - {type: circle, center: [7.858, 8.717], radius: 0.32, name: disk_15}
  - {type: circle, center: [4.055, 10.546], radius: 0.535, name: disk_16}
  - {type: polygon, vertices: [[2.313, 10.226], [1.587, 10.635], [1.245, 10.299], [1.29, 9.821], [1.631, 9.568], [2.249, 9.826]], name: poly_17}
  - {type: rectangle, center: [9.69, 10.268], length: 1.37, width: 0.564, heading: 1.318, name: box_18}
  - {type: circle, center: [10.819, 1.741], radius: 0.403, name: disk_19}
  - {type: rectangle, center: [9.309, 7.824], length: 1.156, width: 0.658, heading: 1.642, name: box_20}
  - {type: rectangle, center: [8.076, 6.328], length: 1.012, width: 0.503, heading: 2.736, name: box_21}
  - {type: rectangle, center: [10.594, 4.074], length: 0.662, width: 0.672, heading: 0.485, name: box_22}
  - {type: rectangle, center: [7.64, 10.825], length: 0.795, width: 0.753, heading: 1.955, name: box_23}
  - {type: polygon, vertices: [[5.291, 4.761], [5.017, 4.622], [4.966, 4.141], [5.192, 3.951], [5.571, 4.005]], name: poly_24}
  - {type: rectangle, center: [10.944, 8.078], length: 0.618, width: 0.389, heading: 0.332, name: box_25}
  - {type: polygon, vertices: [[9.146, 1.274], [8.333, 1.305], [8.447, 0.844], [8.681, 0.736], [9.077, 0.905]], name: poly_26}
  - {type: rectangle, center: [9.141, 4.766], length: 0.7, width: 0.331, heading: 0.594, name: box_27}
  - {type: circle, center: [4.656, 9.033], radius: 0.362, name: disk_28}
  - {type: rectangle, center: [1.064, 2.87], length: 0.613, width: 0.323, heading: 3.117, name: box_29}
  - {type: rectangle, center: [1.031, 6.698], length: 0.676, width: 0.391, heading: 0.35, name: box_30}
  - {type: circle, center: [3.373, 6.639], radius: 0.306, name: disk_31}
  - {type: polygon, vertices: [[6.581, 5.853], [6.478, 6.08], [6.139, 6.21], [5.823, 5.996], [5.847, 5.583], [6.098, 5.414]], name: poly_32}
  - {type: circle, center: [5.796, 0.921], radius: 0.3, name: disk_33}
  - {type: circle, center: [10.932, 9.508], radius: 0.335, name: disk_34}
