#!/usr/bin/env python3
"""Writes scenes/maps/office_map.pgm and scenes/maps/office_map.yaml: a ROS map_server map of one office floor.

The floor is 60 x 54 m at 0.1 m per cell (600 x 540 pixels, P5, 0 = wall, 254 = free). It has an
outer wall, two east-west corridors and one north-south corridor (2.4 m wide, with pillars),
rows of offices and meeting rooms off them (0.2 m walls, 0.9 m doors), an open-plan area with
desk islands, and furniture: desks, cabinets along walls and meeting tables. The layout is drawn
from a fixed seed, so the output is the same on every run (Python's random.Random is stable for
a given seed). Usage: scripts/generate_office_map.py [OUTPUT_DIR]   (default: scenes/maps/)
"""
import os
import random
import sys

RESOLUTION = 0.1  # metres per cell
WIDTH_M, HEIGHT_M = 60.0, 54.0
WALL = 0.2  # wall thickness, metres
DOOR = 0.9  # door width, metres
CORRIDOR = 2.4
FREE, OCCUPIED = 254, 0

W, H = round(WIDTH_M / RESOLUTION), round(HEIGHT_M / RESOLUTION)
grid = [[FREE] * W for _ in range(H)]  # grid[y][x], y = 0 at the bottom of the map


def cell(v):
    return int(round(v / RESOLUTION))


def fill(x0, y0, x1, y1, value=OCCUPIED):
    """Fills the world rectangle [x0, x1] x [y0, y1] (metres)."""
    for y in range(max(0, cell(y0)), min(H, cell(y1))):
        row = grid[y]
        for x in range(max(0, cell(x0)), min(W, cell(x1))):
            row[x] = value


door_centres = []  # (x, y), metres: chairs keep away from them


def hwall(x0, x1, y, doors=()):
    """A horizontal wall from x0 to x1 centred on y, with doors centred at the given x."""
    fill(x0, y - WALL / 2, x1, y + WALL / 2)
    for d in doors:
        fill(d - DOOR / 2, y - WALL, d + DOOR / 2, y + WALL, FREE)
        door_centres.append((d, y))


def vwall(x, y0, y1, doors=()):
    fill(x - WALL / 2, y0, x + WALL / 2, y1)
    for d in doors:
        fill(x - WALL, d - DOOR / 2, x + WALL, d + DOOR / 2, FREE)
        door_centres.append((x, d))


rng = random.Random(20261218)

# Outer wall.
hwall(0, WIDTH_M, WALL / 2)
hwall(0, WIDTH_M, HEIGHT_M - WALL / 2)
vwall(WALL / 2, 0, HEIGHT_M)
vwall(WIDTH_M - WALL / 2, 0, HEIGHT_M)

# Corridors: east-west at y in [17, 19.4] and [35, 37.4], north-south at x in [28.8, 31.2].
south_corridor = (17.0, 17.0 + CORRIDOR)
north_corridor = (35.0, 35.0 + CORRIDOR)
west_x, east_x = 28.8, 28.8 + CORRIDOR
bands = [(WALL, south_corridor[0]), (south_corridor[1], north_corridor[0]), (north_corridor[1], HEIGHT_M - WALL)]


def furnish_office(x0, y0, x1, y1):
    """A cabinet on the west wall, a row of desks and sometimes a meeting table, all kept 1.2 m
    from the north and south walls, where the doors are."""
    w, h = x1 - x0, y1 - y0
    fill(x0 + 0.1, y0 + 1.2, x0 + 0.6, y0 + 1.2 + min(1.6, h / 4))
    desks = rng.randint(1, 3)
    for k in range(desks):
        dx = x0 + 1.0 + k * (w - 1.6) / desks
        dy = y0 + h * rng.uniform(0.35, 0.5)
        fill(dx, dy, dx + min(1.4, (w - 1.6) / desks - 0.8), dy + 0.7)
    if w > 6.0 and h > 7.0 and rng.random() < 0.5:  # a meeting table
        cx, cy = x0 + w / 2, y0 + h * 0.7
        fill(cx - 1.0, cy - 0.5, cx + 1.0, cy + 0.5)


def room_row(x_start, x_end, y0, y1, door_y):
    """Offices between x_start and x_end in the band [y0, y1]; doors in the wall at door_y."""
    x = x_start
    walls = [x_start]
    while x_end - x > 9.0:
        x += rng.choice([4.0, 5.0, 6.0, 7.5])
        walls.append(x)
    walls.append(x_end)
    doors = []
    for a, b in zip(walls, walls[1:]):
        doors.append(a + rng.uniform(0.9, min(2.0, (b - a) / 2)))
    hwall(x_start, x_end, door_y, doors)
    for wx in walls[1:-1]:
        vwall(wx, y0, y1)
    for a, b in zip(walls, walls[1:]):
        furnish_office(a + WALL / 2, y0, b - WALL / 2, y1)


# South band: offices along the south corridor, both sides of the north-south corridor.
room_row(WALL, west_x, WALL, south_corridor[0] - 6.0, south_corridor[0] - 6.0)
room_row(east_x, WIDTH_M - WALL, WALL, south_corridor[0] - 6.0, south_corridor[0] - 6.0)
# Between those offices and the corridor: a row of meeting rooms with doors onto the corridor.
room_row(WALL, west_x, south_corridor[0] - 6.0, south_corridor[0], south_corridor[0])
room_row(east_x, WIDTH_M - WALL, south_corridor[0] - 6.0, south_corridor[0], south_corridor[0])

# Middle band, west: open-plan area with desk islands; east: offices both sides of a wall.
mid0, mid1 = bands[1]
hwall(WALL, west_x, mid0, doors=[4.0, 14.0, 24.0])
hwall(WALL, west_x, mid1, doors=[6.0, 18.0])
for ix in range(4):
    for iy in range(3):
        cx, cy = 3.0 + ix * 6.5, mid0 + 3.0 + iy * 4.6
        fill(cx, cy, cx + 3.2, cy + 1.6)  # an island of four desks
        fill(cx + 1.5, cy - 0.4, cx + 1.7, cy + 2.0)  # its screen divider
room_row(east_x, WIDTH_M - WALL, mid0, mid0 + 7.0, mid0)
room_row(east_x, WIDTH_M - WALL, mid0 + 7.0, mid1, mid1)
vwall(east_x, mid0, mid1, doors=[mid0 + 3.5, mid1 - 3.5])  # side doors into the corridor
vwall(west_x, mid0, mid1, doors=[mid0 + 8.0])

# North band: offices off the north corridor, a kitchen and a large conference room.
room_row(WALL, west_x, north_corridor[1], north_corridor[1] + 7.0, north_corridor[1])
room_row(WALL, west_x, north_corridor[1] + 7.0, HEIGHT_M - WALL, north_corridor[1] + 7.0)
conf_x0, conf_x1 = east_x, east_x + 14.0
hwall(east_x, WIDTH_M - WALL, north_corridor[1], doors=[conf_x0 + 2.0, conf_x1 - 2.0, conf_x1 + 6.0])
vwall(conf_x1, north_corridor[1], HEIGHT_M - WALL)
fill(conf_x0 + 3.0, north_corridor[1] + 4.0, conf_x1 - 3.0, north_corridor[1] + 6.5)  # conference table
room_row(conf_x1, WIDTH_M - WALL, north_corridor[1] + 8.0, HEIGHT_M - WALL, north_corridor[1] + 8.0)
for k in range(4):  # kitchen counters
    fill(conf_x1 + 1.5 + k * 3.5, north_corridor[1] + 3.0, conf_x1 + 3.5 + k * 3.5, north_corridor[1] + 3.8)

# The north-south corridor's walls in the outer bands (doors where the rows meet it).
for y0, y1 in (bands[0], bands[2]):
    vwall(west_x, y0, y1, doors=[(y0 + y1) / 2])
    vwall(east_x, y0, y1, doors=[(y0 + y1) / 2 + 2.0])
# Keep the corridors clear, then add pillars (0.4 m squares every 7.2 m) along their edges.
for c0, c1 in (south_corridor, north_corridor):
    fill(WALL, c0 + WALL / 2, WIDTH_M - WALL, c1 - WALL / 2, FREE)
    for k in range(1, 9):
        px = k * 7.2 - 1.5
        if not west_x - 1.0 < px < east_x + 1.0:
            fill(px, c1 - 0.5, px + 0.4, c1 - 0.1)
fill(west_x + WALL / 2, WALL, east_x - WALL / 2, HEIGHT_M - WALL, FREE)
for y in (6.0, 26.0, 45.0):
    fill(west_x + 0.2, y, west_x + 0.6, y + 0.4)

# Chairs at some desks, and the ragged edges of a scanned map: free cells next to an occupied
# one become occupied with a small probability (one pass, so a door loses at most 0.2 m).
in_corridor = lambda x, y: south_corridor[0] - 0.5 < y < south_corridor[1] + 0.5 or (
    north_corridor[0] - 0.5 < y < north_corridor[1] + 0.5) or west_x - 0.5 < x < east_x + 0.5
chairs = 0
while chairs < 120:
    x, y = rng.uniform(1.0, WIDTH_M - 1.5), rng.uniform(1.0, HEIGHT_M - 1.5)
    if in_corridor(x, y) or any(abs(x - dx) < 1.6 and abs(y - dy) < 1.6 for dx, dy in door_centres):
        continue
    fill(x, y, x + 0.45, y + 0.45)
    chairs += 1
edge = [
    (x, y)
    for y in range(1, H - 1)
    for x in range(1, W - 1)
    if grid[y][x] == FREE
    and OCCUPIED in (grid[y - 1][x], grid[y + 1][x], grid[y][x - 1], grid[y][x + 1])
]
for x, y in edge:
    if rng.random() < 0.15:
        grid[y][x] = OCCUPIED

out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "scenes", "maps")
with open(os.path.join(out_dir, "office_map.pgm"), "wb") as f:
    f.write(b"P5\n# office floor, scripts/generate_office_map.py\n%d %d\n255\n" % (W, H))
    for y in reversed(range(H)):  # the image stores the top row first
        f.write(bytes(grid[y]))
with open(os.path.join(out_dir, "office_map.yaml"), "w") as f:
    f.write("# One office floor, 60 x 54 m at 0.1 m per cell; written by scripts/generate_office_map.py.\n")
    f.write("image: office_map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n")
    f.write("occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n")
