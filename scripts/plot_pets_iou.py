#!/usr/bin/env python3
"""Plots the silhouette IoU per frame of PETS runs as a small PNG (no plotting library).

Usage: scripts/plot_pets_iou.py FRAMES.csv OUT.png

FRAMES.csv is scripts/pets_score.py --frames-out's (person, frame,
person_present, pelvis_in_box, silhouette_iou). One panel per person, top to
bottom in the file's order, each 100 px high: x is the frame since the
person's first tracked frame (1 px per frame, grey lines every 25 frames),
y the IoU from 0 (bottom) to 1 (top, grey lines every 0.2). The curve is
black; below it, a strip per frame: green where the projected pelvis lies in
the person's box, red where not, white where the person has no box.
"""
import csv
import os
import struct
import sys
import zlib

PANEL_H = 100
STRIP_H = 6
GAP = 8
MARGIN = 4


def write_png(path, width, height, pixels):
    """pixels: list of rows of (r, g, b)."""
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in pixels)

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0,
                                                               0, 0)) +
           chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    runs = {}
    with open(sys.argv[1], newline="") as f:
        for row in csv.DictReader(f):
            runs.setdefault(row["person"], []).append(row)
    if not runs:
        raise SystemExit(f"{sys.argv[1]}: no frames")
    longest = max(len(rows) for rows in runs.values())
    width = longest + 2 * MARGIN
    height = len(runs) * (PANEL_H + STRIP_H + GAP) + MARGIN
    pixels = [[(255, 255, 255)] * width for _ in range(height)]
    for index, rows in enumerate(runs.values()):
        top = MARGIN + index * (PANEL_H + STRIP_H + GAP)
        for i in range(longest):
            x = MARGIN + i
            for y in range(top, top + PANEL_H):
                grid = i % 25 == 0 or (top + PANEL_H - 1 - y) % (PANEL_H // 5) == 0
                pixels[y][x] = (215, 215, 215) if grid else (255, 255, 255)
        previous = None
        for i, row in enumerate(rows):
            x = MARGIN + i
            colour = {"1": (40, 170, 40), "0": (210, 40, 40)}.get(row["pelvis_in_box"],
                                                                  (255, 255, 255))
            for y in range(top + PANEL_H + 1, top + PANEL_H + STRIP_H):
                pixels[y][x] = colour
            if row["silhouette_iou"] == "":
                previous = None
                continue
            y = top + PANEL_H - 1 - round(float(row["silhouette_iou"]) * (PANEL_H - 1))
            lo, hi = (y, y) if previous is None else (min(y, previous), max(y, previous))
            for yy in range(lo, hi + 1):
                pixels[yy][x] = (0, 0, 0)
            previous = y
    write_png(sys.argv[2], width, height, pixels)
    return 0


if __name__ == "__main__":
    sys.exit(main())
