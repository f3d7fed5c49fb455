# Fig. 5 (b): a slow car ahead on the road (1 m/s, its rear 5 m ahead of the robot): the
# robot follows it. The road is the straight line from start to goal (amrrt_speed).
name: speed_follow
bounds: {min: [0, 0], max: [45, 30]}
robot:
  footprint: {type: disk, radius: 0.4}
start: {x: 2.0, y: 15.0, heading: 0.0}
goal: {x: 42.0, y: 15.0, heading: 0.0}
dynamic_obstacles:
  - name: slow_car
    footprint: {type: rectangle, length: 4.0, width: 1.8}
    trajectory: {type: constant_velocity, start_time: 0.0, start: {x: 9.0, y: 15.0, heading: 0.0}, velocity: [1.0, 0.0]}
