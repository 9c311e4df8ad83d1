#!/usr/bin/env python3
"""Writes assets/scenes/clouds/table_scan.ply: a synthetic depth-camera scan of a cluttered table
in front of the RV-2F-Q (issue 15), for assets/scenes/table_scan.yaml.

A pinhole camera (480 x 360 rays, 60 degrees across) at (1.25, 0, 0.85) m looks at the table
centre; each ray stops at the first surface it meets (so occluded faces have no points, as in a
real scan) and gets 1 mm of Gaussian range noise (seeded). Surfaces, world frame, z up:

  table top    0.40 x 0.80 m slab, top at z = 0.05, centred at x = 0.55
  box          0.10 x 0.14 x 0.10 m at (0.45, 0.18)
  mug          cylinder r = 0.04, h = 0.11 at (0.50, -0.10)
  ball         sphere r = 0.05 resting at (0.62, 0.06)
  cereal       0.07 x 0.20 x 0.24 m at (0.66, -0.22)

Rays that miss everything (the floor is not scanned) give no point. Binary little-endian PLY,
float32 x y z. Deterministic; run from anywhere:
  scripts/gen_cloud_scene.py
"""
import math
import os
import random
import struct

TOP = 0.05
BOXES = [  # (centre xyz, half extents)
    ((0.55, 0.0, TOP - 0.02), (0.20, 0.40, 0.02)),  # the table top slab
    ((0.45, 0.18, TOP + 0.05), (0.05, 0.07, 0.05)),
    ((0.66, -0.22, TOP + 0.12), (0.035, 0.10, 0.12)),
]
CYLINDERS = [((0.50, -0.10), 0.04, TOP, TOP + 0.11)]  # (centre xy, radius, z0, z1)
SPHERES = [((0.62, 0.06, TOP + 0.05), 0.05)]


def ray_box(o, d, c, h):
    t0, t1 = -math.inf, math.inf
    for k in range(3):
        lo, hi = c[k] - h[k], c[k] + h[k]
        if abs(d[k]) < 1e-15:
            if o[k] < lo or o[k] > hi:
                return None
            continue
        a, b = (lo - o[k]) / d[k], (hi - o[k]) / d[k]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 if 0 < t0 <= t1 else None


def ray_cylinder(o, d, cxy, r, z0, z1):
    best = None
    ox, oy = o[0] - cxy[0], o[1] - cxy[1]
    a = d[0] ** 2 + d[1] ** 2
    b = 2 * (ox * d[0] + oy * d[1])
    c = ox * ox + oy * oy - r * r
    disc = b * b - 4 * a * c
    if a > 0 and disc >= 0:
        t = (-b - math.sqrt(disc)) / (2 * a)
        if t > 0 and z0 <= o[2] + t * d[2] <= z1:
            best = t
    if abs(d[2]) > 1e-15:  # the top cap (the bottom stands on the table)
        t = (z1 - o[2]) / d[2]
        x, y = o[0] + t * d[0] - cxy[0], o[1] + t * d[1] - cxy[1]
        if t > 0 and x * x + y * y <= r * r and (best is None or t < best):
            best = t
    return best


def ray_sphere(o, d, c, r):
    oc = [o[k] - c[k] for k in range(3)]
    b = sum(oc[k] * d[k] for k in range(3))
    disc = b * b - (sum(v * v for v in oc) - r * r)
    if disc < 0:
        return None
    t = -b - math.sqrt(disc)
    return t if t > 0 else None


def normalise(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def scan():
    rng = random.Random(15)
    eye = (1.25, 0.0, 0.85)
    forward = normalise([0.55 - eye[0], 0.0 - eye[1], TOP - eye[2]])
    right = normalise(cross(forward, [0, 0, 1]))
    up = cross(right, forward)
    width, height = 480, 360
    half = math.tan(math.radians(30))
    points = []
    for j in range(height):
        for i in range(width):
            u = (2 * (i + 0.5) / width - 1) * half
            v = (1 - 2 * (j + 0.5) / height) * half * height / width
            d = normalise([forward[k] + u * right[k] + v * up[k] for k in range(3)])
            hits = [ray_box(eye, d, c, h) for c, h in BOXES]
            hits += [ray_cylinder(eye, d, *cy) for cy in CYLINDERS]
            hits += [ray_sphere(eye, d, c, r) for c, r in SPHERES]
            hits = [t for t in hits if t is not None]
            if not hits:
                continue
            t = min(hits) + rng.gauss(0.0, 0.001)
            points.append(tuple(eye[k] + t * d[k] for k in range(3)))
    return points


# The demo trajectory (assets/trajectories/table_scan.csv): from above the table, the arm leans
# in and sweeps J1 across the clutter, touching it twice, then rises again. Waypoints in degrees, linearly interpolated to 100 steps.
WAYPOINTS = [(40, 10, 80, 0, 30, 0), (20, 80, 70, 0, 30, 0), (0, 72, 60, 0, 30, 0),
             (-25, 90, 50, 0, 30, 0), (-40, 10, 80, 0, 30, 0)]


def trajectory(steps=100):
    rows = []
    for s in range(steps):
        t = s / (steps - 1) * (len(WAYPOINTS) - 1)
        k = min(int(t), len(WAYPOINTS) - 2)
        a, b, f = WAYPOINTS[k], WAYPOINTS[k + 1], t - min(int(t), len(WAYPOINTS) - 2)
        rows.append([a[j] + f * (b[j] - a[j]) for j in range(6)])
    return rows


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out_dir = os.path.join(root, "assets", "scenes", "clouds")
    os.makedirs(out_dir, exist_ok=True)
    points = scan()
    path = os.path.join(out_dir, "table_scan.ply")
    with open(path, "wb") as f:
        f.write(b"ply\nformat binary_little_endian 1.0\n")
        f.write(b"comment synthetic scan of a cluttered table (scripts/gen_cloud_scene.py)\n")
        f.write(b"element vertex %d\n" % len(points))
        f.write(b"property float x\nproperty float y\nproperty float z\nend_header\n")
        for p in points:
            f.write(struct.pack("<3f", *p))
    print("wrote %s (%d points)" % (path, len(points)))
    path = os.path.join(root, "assets", "trajectories", "table_scan.csv")
    with open(path, "w") as f:
        f.write("# table_scan demo trajectory: 100 steps, generated by scripts/gen_cloud_scene.py\n")
        f.write("j1[deg],j2[deg],j3[deg],j4[deg],j5[deg],j6[deg]\n")
        for r in trajectory():
            f.write(",".join("%.6f" % v for v in r) + "\n")
    print("wrote %s" % path)


if __name__ == "__main__":
    main()
