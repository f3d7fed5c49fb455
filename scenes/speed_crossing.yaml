# Fig. 5 (c): a car crossing the road at 4 m/s, through s = 9 m at t = 2.5 s: the robot
# yields or passes first, whichever is safe and cheaper. Road: start to goal (amrrt_speed).
name: speed_crossing
bounds: {min: [0, 0], max: [45, 30]}
robot:
  footprint: {type: disk, radius: 0.4}
start: {x: 2.0, y: 15.0, heading: 0.0}
goal: {x: 42.0, y: 15.0, heading: 0.0}
dynamic_obstacles:
  - name: crossing_car
    footprint: {type: rectangle, length: 4.0, width: 1.8}
    trajectory: {type: constant_velocity, start_time: 0.0, start: {x: 11.0, y: 5.0, heading: 1.5708}, velocity: [0.0, 4.0]}
