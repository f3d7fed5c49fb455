# One office floor, 60 x 54 m at 0.1 m per cell; written by scripts/generate_office_map.py.
image: office_map.pgm
resolution: 0.1
origin: [0.0, 0.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.196
negate: 0
