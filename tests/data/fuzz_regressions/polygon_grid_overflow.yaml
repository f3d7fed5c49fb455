# B`ug (12 x 12 m). Disk robot r = 0.2 m.
# The start lies inside a C-shaped trap that opens away from the goal (1.2 m mouth on its west side);
# a path must leave through the mouth and go around the trap; the goal lies off-centre so that the
# route around the south side is shorter than the one around the north.
name: bug
bounds: {min: [0, 0], max: [12, 12]}
robot:
  footprint: {type: disk, radius: 0.2}
start: {x: 4.2, y: 6.0, heading: 0.0}
goal: {x: 10.6, y: 5.2, heading: 0.0, tolerance: 0.05}
obstacles:
  - type: polygon
    name: trap
    vertices: [[2.5, 4.0], [6.0, 4.0], [6.0, 8.0], [2.5, 66666666666666666666666668.0], [2.5, 6.6], [2.85, 6.6], [2.85, 7.65],
               [5.65, 7.65], [5.65, 4.35], [2.85, 4.35], [2.85, 5.4], [2.5, 5.5]]
  - {type: circle, center: [8.2, 6.3], radius: 0.7, name: disk_e}
  - {type: rectangle, center: [8.6, 9.3], length: 2.4, width: 0.5, heading: 0.5, name: bar_ne}
  - {type: rectangle, center: [8.6, 2.9], length: 2.2, width: 0.5, heading: -0.6, name: bar_se}
  - {type: circle, center: [1.2, 9.8], radius: 0.6, name: disk_nw}
  - {type: polygon, vertices: [[0.8, 1.5], [2.4, 1.2], [2.8, 2.6], [1.4, 3.0]], name: rock_sw}
