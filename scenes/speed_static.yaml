# Fig. 5 (d): a static block on the road at s = 8 m: the robot slows down and stops before
# it. Road: the straight line from start to goal (amrrt_speed).
name: speed_static
bounds: {min: [0, 0], max: [45, 30]}
robot:
  footprint: {type: disk, radius: 0.4}
start: {x: 2.0, y: 15.0, heading: 0.0}
goal: {x: 42.0, y: 15.0, heading: 0.0}
obstacles:
  - {type: rectangle, center: [10.0, 15.0], length: 1.0, width: 2.0, name: block}
