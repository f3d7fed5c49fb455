# Start and goal from problem 0 of small.map.scen; bounds from the map's extent.
name: small_movingai
robot: {footprint: {type: disk, radius: 0.1}}
map:
  type: movingai
  file: small.map
  resolution: 0.5
  origin: [1.0, 2.0]
  scenario: {file: small.map.scen, index: 0}
