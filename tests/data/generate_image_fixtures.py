#!/usr/bin/env python3
"""Writes the small map images used by test_grid_map.cpp (run once; the outputs are committed).

All images show the same 4 x 3 map (top row first). With map_server's default thresholds
(occupied 0.65, free 0.196) the grey values mean: 0 occupied, 254 free, 205 unknown
(p = 0.19608), 89 occupied (p = 0.6510), 90 unknown (p = 0.6471).
"""
import struct
import zlib

GREY = [[0, 254, 254, 254],
        [254, 205, 89, 90],
        [254, 254, 254, 0]]


def png(path, width, height, colour_type, bit_depth, rows):
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + row for row in rows)  # filter type 0 on every row
    data = (b"\x89PNG\r\n\x1a\n"
            + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(data)


png("map_grey8.png", 4, 3, 0, 8, [bytes(r) for r in GREY])
png("map_grey16.png", 4, 3, 0, 16, [b"".join(struct.pack(">H", v * 257) for v in r) for r in GREY])
# RGB: each pixel's channels average (integer division, as map_server) to the grey value above,
# except (89, 90, 90) whose exact mean 89.67 would round to 90.
RGB = [[(0, 0, 1), (255, 255, 253), (254, 254, 254), (254, 254, 254)],
       [(254, 254, 254), (205, 205, 205), (89, 90, 90), (90, 90, 90)],
       [(254, 254, 254), (254, 254, 254), (254, 254, 254), (0, 0, 0)]]
png("map_rgb8.png", 4, 3, 2, 8, [bytes(c for px in r for c in px) for r in RGB])
# Grey + alpha, 2 x 2: between-threshold grey 150 opaque and half transparent; occupied 0 and
# free 254 fully transparent.
GA = [[(150, 255), (150, 128)],
      [(0, 0), (254, 0)]]
png("map_grey_alpha8.png", 2, 2, 4, 8, [bytes(c for px in r for c in px) for r in GA])

with open("map_p5.pgm", "wb") as f:
    f.write(b"P5\n# CREATOR: generate_image_fixtures.py\n4 3\n255\n" + bytes(v for r in GREY for v in r))
with open("map_p5_16bit.pgm", "wb") as f:
    f.write(b"P5 4 3 65535\n" + b"".join(struct.pack(">H", v * 257) for r in GREY for v in r))
with open("map_p2.pgm", "w") as f:
    f.write("P2\n# ASCII version of map_p5.pgm\n4 3\n# maxval follows\n255\n")
    for r in GREY:
        f.write(" ".join(str(v) for v in r) + "\n")
