# Simple (16 x 16 m). Disk robot r = 0.2 m.
# Four large obstacles (a disk, two rotated slabs and a convex pentagon) across the diagonal.
name: simple
bounds: {min: [0, 0], max: [16, 16]}
robot:
  footprint: {type: disk, radius: 0.2}
start: {x: 1.5, y: 1.5, heading: 0.7854}
goal: {x: 14.5, y: 14.5, heading: 0.7854, tolerance: 0.05}
obstacles:
  - {type: circle, center: [6.3, 7.0], radius: 2.2, name: disk}
  - {type: rectangle, center: [11.2, 4.6], length: 6.0, width: 1.4, heading: 1.0, name: slab}
  - {type: polygon, vertices: [[9.2, 10.0], [12.2, 9.4], [13.3, 11.8], [11.2, 13.8], [8.8, 12.6]], name: pentagon}
  - {type: rectangle, center: [3.8, 12.6], length: 5.0, width: 1.2, heading: -0.5, name: beam}
