# Office floor (60 x 54 m, ROS map at 0.1 m per cell: scenes/maps/office_map.yaml, drawn by
# scripts/generate_office_map.py). Disk robot r = 0.25 m, from an office in the south-west corner
# to one in the north-east corner, through doors and corridors.
name: office
robot:
  footprint: {type: disk, radius: 0.25}
start: {x: 3.0, y: 3.5, heading: 0.0}
goal: {x: 57.0, y: 50.0, heading: 1.5708, tolerance: 0.1}
map: {type: ros, file: maps/office_map.yaml}
