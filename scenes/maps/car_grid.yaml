# Written by scripts/make_car_grid_map.py (the street block of scenes/car_grid.yaml).
image: car_grid.pgm
resolution: 0.2
origin: [0.0, 0.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.196
negate: 0
mode: trinary
