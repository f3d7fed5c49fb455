bounds: {min: [-1.0, 2.0], max: [1.0, 3.5]}
robot: {footprint: {type: disk, radius: 0.1}}
start: {x: -0.25, y: 2.25}
goal: {x: 0.25, y: 3.25, heading: 1.5, tolerance: 0.05}
obstacles:
  - {type: circle, center: [0.75, 3.25], radius: 0.1, name: post}
map: {type: ros, file: ros_map.yaml}
