# Fig. 5 (a): free road. The road is the straight line from start to goal (amrrt_speed).
name: speed_free
bounds: {min: [0, 0], max: [45, 30]}
robot:
  footprint: {type: disk, radius: 0.4}
start: {x: 2.0, y: 15.0, heading: 0.0}
goal: {x: 42.0, y: 15.0, heading: 0.0}
