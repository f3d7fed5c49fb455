# Hard (16 x 16 m). Disk robot r = 0.2 m.
# A maze of 4 x 4 rooms (4 m, walls 0.2 m thick) joined by 1.0 m doors (2.5 robot diameters), with three
# diagonal baffles whose tips leave 0.8-1.2 m passages. Generated once by a small script from the door
# list (vertical wall lines x = 4, 8, 12: doors at y = {1, 7.3, 14}, {3, 4.8, 10}, {1, 13}; horizontal
# lines y = 4, 8, 12: doors at x = {3, 15}, {1, 11.2, 13}, {3, 8.8, 15}). Wall v<x>_<k> is the k-th piece
# of the vertical line x, h<y>_<k> of the horizontal line y; consecutive pieces frame a door.
name: hard
bounds: {min: [0, 0], max: [16, 16]}
robot:
  footprint: {type: disk, radius: 0.2}
start: {x: 1.0, y: 1.0, heading: 0.0}
goal: {x: 15.0, y: 15.0, heading: 1.5708, tolerance: 0.05}
obstacles:
  - {type: rectangle, center: [4, 0.25], length: 0.2, width: 0.5, name: v4_0}
  - {type: rectangle, center: [4, 4.15], length: 0.2, width: 5.3, name: v4_1}
  - {type: rectangle, center: [4, 10.65], length: 0.2, width: 5.7, name: v4_2}
  - {type: rectangle, center: [4, 15.25], length: 0.2, width: 1.5, name: v4_3}
  - {type: rectangle, center: [8, 1.25], length: 0.2, width: 2.5, name: v8_0}
  - {type: rectangle, center: [8, 3.9], length: 0.2, width: 0.8, name: v8_1}
  - {type: rectangle, center: [8, 7.4], length: 0.2, width: 4.2, name: v8_2}
  - {type: rectangle, center: [8, 13.25], length: 0.2, width: 5.5, name: v8_3}
  - {type: rectangle, center: [12, 0.25], length: 0.2, width: 0.5, name: v12_0}
  - {type: rectangle, center: [12, 7], length: 0.2, width: 11, name: v12_1}
  - {type: rectangle, center: [12, 14.75], length: 0.2, width: 2.5, name: v12_2}
  - {type: rectangle, center: [1.25, 4], length: 2.5, width: 0.2, name: h4_0}
  - {type: rectangle, center: [9, 4], length: 11, width: 0.2, name: h4_1}
  - {type: rectangle, center: [15.75, 4], length: 0.5, width: 0.2, name: h4_2}
  - {type: rectangle, center: [0.25, 8], length: 0.5, width: 0.2, name: h8_0}
  - {type: rectangle, center: [6.1, 8], length: 9.2, width: 0.2, name: h8_1}
  - {type: rectangle, center: [12.1, 8], length: 0.8, width: 0.2, name: h8_2}
  - {type: rectangle, center: [14.75, 8], length: 2.5, width: 0.2, name: h8_3}
  - {type: rectangle, center: [1.25, 12], length: 2.5, width: 0.2, name: h12_0}
  - {type: rectangle, center: [5.9, 12], length: 4.8, width: 0.2, name: h12_1}
  - {type: rectangle, center: [11.9, 12], length: 5.2, width: 0.2, name: h12_2}
  - {type: rectangle, center: [15.75, 12], length: 0.5, width: 0.2, name: h12_3}
  - {type: rectangle, center: [5.8, 5.5], length: 3.225, width: 0.2, heading: 1.0517, name: baffle_a}
  - {type: rectangle, center: [9.45, 9.6], length: 3.138, width: 0.2, heading: 0.3923, name: baffle_b}
  - {type: rectangle, center: [6, 2.45], length: 3.312, width: 0.2, heading: -1.0666, name: baffle_c}
