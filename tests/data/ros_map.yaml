# map_server map over map_p5.pgm (see generate_image_fixtures.py for its pixels)
image: map_p5.pgm
resolution: 0.5
origin: [-1.0, 2.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.196
negate: 0
