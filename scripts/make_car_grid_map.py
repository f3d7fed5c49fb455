#!/usr/bin/env python3
"""Writes scenes/maps/car_grid.pgm and scenes/maps/car_grid.yaml: the street block of scenes/car_grid.yaml
as a ROS map_server occupancy grid, 60 x 50 m at 0.2 m per cell (300 x 250 pixels, binary PGM).

Deterministic (no randomness): run it again and the files come out byte-identical. Layout (metres, world
frame, origin at the lower-left corner): road A along y in [6, 14], road B along y in [34, 42], both the
map's full width, joined by road C along x in [26, 34]; the junction corners of the two blocks between them
are kerbs rounded on 4 m; parked cars (4.5 x 1.8 m) along the kerbs. Buildings are black (occupied) within
0.6 m of a road, unknown (205) inside, as a SLAM map shows them; roads are white (254).

Usage: scripts/make_car_grid_map.py [output directory, default scenes/maps next to this script]
"""
import math
import os
import sys

RES = 0.2
WIDTH_M, HEIGHT_M = 60.0, 50.0
COLS, ROWS = int(round(WIDTH_M / RES)), int(round(HEIGHT_M / RES))
ROADS = [(0.0, 6.0, 60.0, 14.0), (0.0, 34.0, 60.0, 42.0), (26.0, 6.0, 34.0, 42.0)]  # (x0, y0, x1, y1)
KERB_RADIUS = 4.0
# Convex block corners at the junctions: (corner, direction into the road along x, along y).
CORNERS = [((26.0, 14.0), 1, -1), ((26.0, 34.0), 1, 1), ((34.0, 14.0), -1, -1), ((34.0, 34.0), -1, 1)]
PARKED = [(12.0, 6.2, 16.5, 8.0), (40.0, 6.2, 44.5, 8.0), (32.2, 20.0, 34.0, 24.5), (14.0, 40.2, 18.5, 42.0)]
WALL = 0.6


def on_road(x, y):
    if any(x0 <= x <= x1 and y0 <= y <= y1 for x0, y0, x1, y1 in ROADS):
        return True
    for (cx, cy), sx, sy in CORNERS:  # the rounded-off part of a block corner is road
        # The kerb circle's centre lies KERB_RADIUS inside the block from the corner along both edges.
        ox, oy = cx - sx * KERB_RADIUS, cy - sy * KERB_RADIUS
        in_square = 0 <= (x - ox) * sx <= KERB_RADIUS and 0 <= (y - oy) * sy <= KERB_RADIUS
        if in_square and math.hypot(x - ox, y - oy) > KERB_RADIUS:
            return True
    return False


def pixel(col, row):
    x, y = (col + 0.5) * RES, HEIGHT_M - (row + 0.5) * RES  # row 0 is the top of the map
    if any(x0 <= x <= x1 and y0 <= y <= y1 for x0, y0, x1, y1 in PARKED):
        return 0
    if on_road(x, y):
        return 254
    near_road = any(on_road(x + dx * WALL, y + dy * WALL) for dx in (-1, 0, 1) for dy in (-1, 0, 1))
    return 0 if near_road else 205


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "scenes", "maps")
    os.makedirs(out, exist_ok=True)
    data = bytes(pixel(c, r) for r in range(ROWS) for c in range(COLS))
    with open(os.path.join(out, "car_grid.pgm"), "wb") as f:
        f.write(b"P5\n# scripts/make_car_grid_map.py\n%d %d\n255\n" % (COLS, ROWS))
        f.write(data)
    with open(os.path.join(out, "car_grid.yaml"), "w") as f:
        f.write("# Written by scripts/make_car_grid_map.py (the street block of scenes/car_grid.yaml).\n"
                "image: car_grid.pgm\nresolution: 0.2\norigin: [0.0, 0.0, 0.0]\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\nmode: trinary\n")


if __name__ == "__main__":
    main()
