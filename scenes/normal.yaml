# Normal (6 x 6 m), the default scene. Disk robot r = 0.1 m.
# The straight start-goal line is blocked by the hub disk; the barrier hub/wall_nw/wall_se across the
# anti-diagonal leaves a tempting 0.50 m gap (2.5 robot diameters) between hub and wall_nw that saves
# length over the 0.80 m gap between hub and wall_se and the routes around the walls' ends.
name: normal
bounds: {min: [0, 0], max: [6, 6]}
robot:
  footprint: {type: disk, radius: 0.1}
start: {x: 0.5, y: 0.5, heading: 0.7854}
goal: {x: 5.5, y: 5.5, heading: 0.7854, tolerance: 0.05}
obstacles:
  - {type: circle, center: [3.247, 2.753], radius: 0.55, name: hub}
  - {type: rectangle, center: [1.798, 4.202], length: 2.0, width: 0.35, heading: 2.3562, name: wall_nw}
  - {type: rectangle, center: [4.732, 1.268], length: 1.5, width: 0.35, heading: 2.3562, name: wall_se}
  - {type: circle, center: [1.45, 1.5], radius: 0.45, name: disk_sw}
  - {type: rectangle, center: [2.75, 0.85], length: 1.0, width: 0.3, heading: 0.4, name: box_s}
  - {type: circle, center: [0.9, 2.9], radius: 0.4, name: disk_w}
  - {type: circle, center: [4.3, 4.3], radius: 0.4, name: disk_ne}
  - {type: rectangle, center: [3.0, 5.17], length: 1.2, width: 0.28, heading: -0.3, name: box_n}
  - {type: circle, center: [5.15, 3.3], radius: 0.35, name: disk_e}
