#!/usr/bin/env python3
"""Reference points for tests/camera/tsai_import_test.cc, computed from Tsai's
published model (R. Y. Tsai 1987, Willson's parameterisation) with nothing but
Python's math module, independently of the C++ importer.

For a few pixels of assets/pets2009/View_001.xml: the distorted pixel -> the
undistorted sensor point (closed form: Xu = Xd (1 + kappa1 r_d^2)) -> the ray
-> its meeting point with the ground Z = 0 (the file's world, mm). A camera
that reproduces Tsai's model must project each ground point back onto its
pixel. Then the forward direction: the point 1700 mm above each ground
point -> camera -> undistorted sensor point -> distorted (r_d solving
r_d (1 + kappa1 r_d^2) = r_u, by bisection) -> pixel.
Run: python3 tests/camera/tsai_reference_points.py
"""
import math
import xml.etree.ElementTree as ET

root = ET.parse("assets/pets2009/View_001.xml").getroot()
g, i, e = (root.find(n).attrib for n in ("Geometry", "Intrinsic", "Extrinsic"))
f, k, cx, cy, sx = (float(i[n]) for n in ("focal", "kappa1", "cx", "cy", "sx"))
dpx = float(g["dx"]) * float(g["ncx"]) / float(g["nfx"])
dpy = float(g["dy"])
T = [float(e[n]) for n in ("tx", "ty", "tz")]
sa, ca = math.sin(float(e["rx"])), math.cos(float(e["rx"]))
sb, cb = math.sin(float(e["ry"])), math.cos(float(e["ry"]))
sg, cg = math.sin(float(e["rz"])), math.cos(float(e["rz"]))
# Tsai's r1..r9 (row-major cam_from_world).
R = [[cb * cg, cg * sa * sb - ca * sg, sa * sg + ca * cg * sb],
     [cb * sg, sa * sb * sg + ca * cg, ca * sb * sg - cg * sa],
     [-sb, cb * sa, ca * cb]]
# Camera centre C = -R^T T.
C = [-sum(R[r][c] * T[r] for r in range(3)) for c in range(3)]
for u, v in [(100.0, 450.0), (384.0, 288.0), (700.0, 200.0), (20.0, 560.0), (600.0, 520.0)]:
    xd, yd = (u - cx) * dpx / sx, (v - cy) * dpy
    s = 1.0 + k * (xd * xd + yd * yd)
    ray_cam = [xd * s / f, yd * s / f, 1.0]
    ray = [sum(R[r][c] * ray_cam[r] for r in range(3)) for c in range(3)]  # R^T ray_cam
    depth = -C[2] / ray[2]
    X = [C[c] + depth * ray[c] for c in range(3)]
    print("ground {{%.1f, %.1f}, {%.6f, %.6f, 0.0}}," % (u, v, X[0], X[1]))
    head = [X[0], X[1], 1700.0]
    xc = [sum(R[r][c] * head[c] for c in range(3)) + T[r] for r in range(3)]
    xu, yu = f * xc[0] / xc[2], f * xc[1] / xc[2]
    ru = math.hypot(xu, yu)
    lo, hi = 0.0, ru
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid * (1.0 + k * mid * mid) < ru else (lo, mid)
    rd = 0.5 * (lo + hi)
    print("head {{%.6f, %.6f}, {%.6f, %.6f, 1700.0}}," %
          (xu * rd / ru * sx / dpx + cx, yu * rd / ru / dpy + cy, X[0], X[1]))
