#!/usr/bin/env python3
"""Generates the RV-2F-Q robot description in assets/robots/rv2fq/ (python3 stdlib only).

Writes, from the one dimension table below:
  meshes/<link>.stl   binary STL link meshes made of boxes and cylinders (outward, CCW faces)
  rv2fq.urdf          joints from the published dimensions, a <visual> mesh per link and, for the
                      six moving links, a <collision><box> that is the mesh's bounding box
  rv2fq.srdf          <disable_collisions> for adjacent pairs and for pairs whose boxes can never
                      touch inside the joint limits (checked on a joint grid, see below)

Run from the repository root:  python3 scripts/gen_rv2fq_meshes.py [--print-only]
The collision boxes and the pair analysis are printed either way.

Frames: every link frame sits on its parent joint's axis and, at the zero pose (arm straight up),
is aligned with the world (x forward, z up). The elbow offset of 0.050 m lies in the J4 joint
origin (x = -0.050 in link3), so the forearm, wrist and flange run along the vertical line
x = -0.050, y = 0.
"""

import math
import os
import random
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import meshgen  # noqa: E402

# --------------------------------------------------------------------------------------------
# Published dimensions (metres) and limits (degrees) of the Mitsubishi RV-2F-Q.
BASE_TO_J1 = 0.100     # our choice: J1's frame sits on top of the base housing
J2_HEIGHT = 0.295      # J2 axis above the mounting face
UPPER_ARM = 0.230      # J2 -> J3
ELBOW_OFFSET = 0.050   # J3 -> J4 lateral offset, toward -x at the zero pose
FOREARM = 0.270        # J3 -> J5 along the arm
J3_TO_J4 = 0.100       # our choice: where J4's frame sits along the forearm axis
WRIST = 0.070          # J5 -> flange

# name, parent, child, origin xyz in parent, axis, lower deg, upper deg, max speed deg/s
JOINTS = [
    ("j1", "base_link", "link1", (0.0, 0.0, BASE_TO_J1), (0, 0, 1), -240, 240, 300),
    ("j2", "link1", "link2", (0.0, 0.0, J2_HEIGHT - BASE_TO_J1), (0, 1, 0), -120, 120, 150),
    ("j3", "link2", "link3", (0.0, 0.0, UPPER_ARM), (0, 1, 0), 0, 160, 300),
    ("j4", "link3", "link4", (-ELBOW_OFFSET, 0.0, J3_TO_J4), (0, 0, 1), -200, 200, 450),
    ("j5", "link4", "link5", (0.0, 0.0, FOREARM - J3_TO_J4), (0, 1, 0), -120, 120, 450),
    ("j6", "link5", "link6", (0.0, 0.0, WRIST), (0, 0, 1), -360, 360, 720),
]
LINKS = ["base_link", "link1", "link2", "link3", "link4", "link5", "link6"]
MOVING = LINKS[1:]


# --------------------------------------------------------------------------------------------
# Primitive meshes, in the link frame. A primitive is a list of triangles (three xyz tuples),
# counter-clockwise seen from outside.
def box(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    c = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (3, 0, 4, 7)]
    tris = []
    for a, b, cc, d in quads:
        tris.append((c[a], c[b], c[cc]))
        tris.append((c[a], c[cc], c[d]))
    return tris


def cylinder(axis, centre, radius, lo, hi, segments=32):
    """Closed cylinder along `axis` ('x', 'y' or 'z') through `centre`, from lo to hi along the axis
    (relative to centre). Segments is a multiple of 4 so the bounding box is exactly +-radius."""
    # (u, v, w): w along the axis, (u, v, w) right-handed.
    perm = {"x": (1, 2, 0), "y": (2, 0, 1), "z": (0, 1, 2)}[axis]

    def point(u, v, w):
        p = [0.0, 0.0, 0.0]
        p[perm[0]], p[perm[1]], p[perm[2]] = u, v, w
        return (p[0] + centre[0], p[1] + centre[1], p[2] + centre[2])

    ring = []
    for k in range(segments):
        a = 2.0 * math.pi * k / segments
        ring.append((round(radius * math.cos(a), 12), round(radius * math.sin(a), 12)))
    tris = []
    bottom_c, top_c = point(0.0, 0.0, lo), point(0.0, 0.0, hi)
    for k in range(segments):
        u0, v0 = ring[k]
        u1, v1 = ring[(k + 1) % segments]
        b0, b1 = point(u0, v0, lo), point(u1, v1, lo)
        t0, t1 = point(u0, v0, hi), point(u1, v1, hi)
        tris.append((b0, b1, t1))
        tris.append((b0, t1, t0))
        tris.append((top_c, t0, t1))
        tris.append((bottom_c, b1, b0))
    return tris


# Link shapes. Joint hubs are cylinders on the joint axes, arms are boxes between them.
def link_primitives():
    z2 = J2_HEIGHT - BASE_TO_J1
    z5 = FOREARM - J3_TO_J4
    return {
        "base_link": [
            box((-0.090, -0.080, 0.000), (0.090, 0.080, 0.015)),          # mounting plate
            cylinder("z", (0, 0, 0), 0.075, 0.015, BASE_TO_J1),            # base housing
        ],
        "link1": [
            cylinder("z", (0, 0, 0), 0.070, 0.000, 0.130),                 # turret
            box((-0.060, -0.065, 0.100), (0.060, 0.065, z2)),              # shoulder block
            cylinder("y", (0, 0, z2), 0.060, -0.065, 0.065),               # J2 housing
        ],
        "link2": [
            cylinder("y", (0, 0, 0), 0.050, -0.045, 0.045),                # J2 hub
            box((-0.040, -0.045, 0.000), (0.040, 0.045, UPPER_ARM)),       # upper arm
            cylinder("y", (0, 0, UPPER_ARM), 0.050, -0.045, 0.045),        # J3 hub
        ],
        "link3": [
            cylinder("y", (0, 0, 0), 0.050, -0.050, 0.050),                # elbow hub
            box((-0.095, -0.050, 0.000), (0.050, 0.050, J3_TO_J4)),        # elbow housing
        ],
        "link4": [
            cylinder("z", (0, 0, 0), 0.040, 0.000, z5 - 0.045),            # forearm tube
            box((-0.040, -0.040, z5 - 0.050), (0.040, 0.040, z5)),          # wrist fork
            cylinder("y", (0, 0, z5), 0.040, -0.040, 0.040),               # J5 housing
        ],
        "link5": [
            cylinder("y", (0, 0, 0), 0.030, -0.032, 0.032),                # J5 hub
            cylinder("z", (0, 0, 0), 0.030, 0.000, WRIST - 0.010),         # wrist body
        ],
        "link6": [
            cylinder("z", (0, 0, 0), 0.025, -0.010, 0.000),                # flange plate
        ],
    }


def write_binary_stl(path, name, tris):
    meshgen.write_binary_stl(path, "manipcd %s (scripts/gen_rv2fq_meshes.py)" % name, tris)


def floor_mm(x):
    return math.floor(round(x * 1000.0, 6)) / 1000.0


def ceil_mm(x):
    return math.ceil(round(x * 1000.0, 6)) / 1000.0


def bounding_box(tris):
    """Axis-aligned box of the mesh in the link frame, rounded outward to the millimetre (the mesh
    is stored in float32; the rounding keeps every stored vertex inside)."""
    pts = [p for t in tris for p in t]
    lo = [floor_mm(min(p[i] for p in pts)) for i in range(3)]
    hi = [ceil_mm(max(p[i] for p in pts)) for i in range(3)]
    return lo, hi


# --------------------------------------------------------------------------------------------
# Rigid transforms as (R, t) with R a 3x3 row-major list.
def rot(axis, angle):
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(A, v):
    return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]


def compose(X, Y):
    R, t = X
    S, u = Y
    return matmul(R, S), [a + b for a, b in zip(matvec(R, u), t)]


IDENTITY = ([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], [0.0, 0.0, 0.0])


def forward_kinematics(q):
    """World pose of every link; q is a dict joint name -> radians (missing joints are 0)."""
    poses = {"base_link": IDENTITY}
    for name, parent, child, xyz, axis, _, _, _ in JOINTS:
        X_PJ = (IDENTITY[0], list(xyz))
        poses[child] = compose(compose(poses[parent], X_PJ), (rot(axis, q.get(name, 0.0)), [0, 0, 0]))
    return poses


def obb_in_world(pose, lo, hi, grow=0.0):
    R, t = pose
    c_L = [(a + b) / 2 for a, b in zip(lo, hi)]
    half = [(b - a) / 2 + grow for a, b in zip(lo, hi)]
    c_W = [a + b for a, b in zip(matvec(R, c_L), t)]
    axes = [[R[0][j], R[1][j], R[2][j]] for j in range(3)]
    return c_W, axes, half


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def obbs_overlap(A, B):
    """Separating-axis test (15 axes); touching counts as overlap."""
    ca, ua, ea = A
    cb, ub, eb = B
    d = [cb[i] - ca[i] for i in range(3)]
    axes = ua + ub + [cross(x, y) for x in ua for y in ub]
    for L in axes:
        n2 = dot(L, L)
        if n2 < 1e-18:
            continue
        ra = sum(ea[i] * abs(dot(ua[i], L)) for i in range(3))
        rb = sum(eb[i] * abs(dot(ub[i], L)) for i in range(3))
        if abs(dot(d, L)) > ra + rb + 1e-12 * math.sqrt(n2):
            return False
    return True


def analyse_pairs(boxes, budget=60000):
    """For each non-adjacent pair of moving links, searches a grid over the joints between them
    (the only ones that change their relative pose; the grid includes the limits) for an overlap
    of the boxes, box b grown by a margin that covers the motion between grid points: half a grid
    step per joint times a bound on the distance of box b from that joint's axis, plus 2 mm. No
    overlap anywhere proves the pair can never touch, so it may be disabled."""
    index = {name: i for i, name in enumerate(LINKS)}
    result = {}
    for ia, a in enumerate(MOVING):
        for b in MOVING[ia + 1:]:
            between = JOINTS[index[a]:index[b]]  # joints j_{a+1} .. j_b
            if len(between) == 1:
                result[(a, b)] = ("Adjacent", 0, 0.0, None)
                continue
            n = max(3, int(round(budget ** (1.0 / len(between)))))
            lo_b, hi_b = boxes[b]
            corner = math.sqrt(sum(max(abs(l), abs(h)) ** 2 for l, h in zip(lo_b, hi_b)))
            margin = 0.002
            grids = []
            for k, joint in enumerate(between):
                lo, hi = math.radians(joint[5]), math.radians(joint[6])
                step = (hi - lo) / (n - 1)
                # Reach of box b from joint k: the chain lengths after it plus b's farthest corner.
                reach = sum(math.sqrt(dot(j[3], j[3])) for j in between[k + 1:]) + corner
                margin += 0.5 * step * reach
                grids.append([lo + step * i for i in range(n)])
            combos = [[]]
            for g in grids:
                combos = [c + [v] for c in combos for v in g]
            random.Random(0).shuffle(combos)
            def first_overlap(grow):
                for values in combos:
                    q = {j[0]: v for j, v in zip(between, values)}
                    poses = forward_kinematics(q)
                    if obbs_overlap(obb_in_world(poses[a], *boxes[a]),
                                    obb_in_world(poses[b], *boxes[b], grow=grow)):
                        return q
                return None

            if first_overlap(margin) is None:
                result[(a, b)] = ("Never", len(combos), margin, None)
            else:
                # Kept in I either way; a witness (boxes touching, no margin) shows it is real.
                result[(a, b)] = ("Possible", len(combos), margin, first_overlap(0.0))
    return result


# --------------------------------------------------------------------------------------------
def fmt(x):
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def vec(v):
    return " ".join(fmt(x) for x in v)


def write_urdf(path, boxes):
    out = []
    out.append('<?xml version="1.0"?>')
    out.append("<!-- Mitsubishi RV-2F-Q, authored for manipcd from the published dimensions (see")
    out.append("     README.md); generated by scripts/gen_rv2fq_meshes.py, do not edit by hand.")
    out.append("     Zero pose: arm straight up, every link frame aligned with the base frame")
    out.append("     (x forward, z up). Collision boxes enclose the link meshes. -->")
    out.append('<robot name="rv2fq">')
    out.append('  <material name="rv2fq_white"><color rgba="0.92 0.92 0.90 1"/></material>')
    out.append('  <material name="rv2fq_grey"><color rgba="0.35 0.36 0.38 1"/></material>')
    for name in LINKS:
        material = "rv2fq_grey" if name in ("base_link", "link6") else "rv2fq_white"
        out.append('  <link name="%s">' % name)
        out.append("    <visual>")
        out.append('      <origin xyz="0 0 0" rpy="0 0 0"/>')
        out.append('      <geometry><mesh filename="meshes/%s.stl"/></geometry>' % name)
        out.append('      <material name="%s"/>' % material)
        out.append("    </visual>")
        if name in MOVING:
            lo, hi = boxes[name]
            centre = [(a + b) / 2 for a, b in zip(lo, hi)]
            size = [b - a for a, b in zip(lo, hi)]
            out.append("    <collision>")
            out.append('      <origin xyz="%s" rpy="0 0 0"/>' % vec(centre))
            out.append('      <geometry><box size="%s"/></geometry>' % vec(size))
            out.append("    </collision>")
        out.append("  </link>")
    out.append('  <link name="tool0"/>')
    for name, parent, child, xyz, axis, lower, upper, speed in JOINTS:
        out.append('  <joint name="%s" type="revolute">' % name)
        out.append('    <parent link="%s"/>' % parent)
        out.append('    <child link="%s"/>' % child)
        out.append('    <origin xyz="%s" rpy="0 0 0"/>' % vec(xyz))
        out.append('    <axis xyz="%s"/>' % vec(axis))
        out.append('    <limit lower="%r" upper="%r" effort="10" velocity="%r"/>'
                   % (math.radians(lower), math.radians(upper), math.radians(speed)))
        out.append("  </joint>")
    out.append("  <!-- tool0: the flange frame for tools; it coincides with link6's frame. -->")
    out.append('  <joint name="flange_to_tool0" type="fixed">')
    out.append('    <parent link="link6"/>')
    out.append('    <child link="tool0"/>')
    out.append('    <origin xyz="0 0 0" rpy="0 0 0"/>')
    out.append("  </joint>")
    out.append("</robot>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def write_srdf(path, pairs):
    out = []
    out.append('<?xml version="1.0"?>')
    out.append("<!-- Semantic description of the RV-2F-Q (MoveIt SRDF convention), generated by")
    out.append("     scripts/gen_rv2fq_meshes.py. Adjacent: links that share a joint. Never: the")
    out.append("     collision boxes cannot touch anywhere inside the joint limits (proved on a")
    out.append("     joint grid with a margin covering the grid spacing). base_link carries no")
    out.append("     collision geometry, so it appears in no pair. -->")
    out.append('<robot name="rv2fq">')
    out.append('  <group name="manipulator">')
    out.append('    <chain base_link="base_link" tip_link="tool0"/>')
    out.append("  </group>")
    out.append('  <group_state name="zero" group="manipulator">')
    for j in JOINTS:
        out.append('    <joint name="%s" value="0"/>' % j[0])
    out.append("  </group_state>")
    out.append('  <end_effector name="flange" parent_link="tool0" group="manipulator"/>')
    for (a, b), (reason, _, _, _) in pairs.items():
        if reason != "Possible":
            out.append('  <disable_collisions link1="%s" link2="%s" reason="%s"/>' % (a, b, reason))
    out.append("</robot>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    print_only = "--print-only" in sys.argv[1:]
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out_dir = os.path.join(root, "assets", "robots", "rv2fq")
    mesh_dir = os.path.join(out_dir, "meshes")
    prims = link_primitives()
    meshes = {name: [t for p in prims[name] for t in p] for name in LINKS}
    boxes = {name: bounding_box(meshes[name]) for name in LINKS}

    print("collision boxes (link frame): centre xyz / size xyz, metres")
    for name in MOVING:
        lo, hi = boxes[name]
        centre = [(a + b) / 2 for a, b in zip(lo, hi)]
        size = [b - a for a, b in zip(lo, hi)]
        print("  %-6s centre (%s)  size (%s)  triangles %d"
              % (name, vec(centre), vec(size), len(meshes[name])))

    pairs = analyse_pairs(boxes)
    print("pairs of moving links:")
    for (a, b), (reason, samples, margin, witness) in pairs.items():
        line = "  %-6s %-6s %-9s grid %6d  margin %.4f m" % (a, b, reason, samples, margin)
        if witness:
            line += "  touching at " + ", ".join(
                "%s=%.0f deg" % (k, math.degrees(v)) for k, v in witness.items())
        print(line)
    zero = forward_kinematics({})
    for (a, b), (reason, _, _, _) in pairs.items():
        if reason == "Possible" and obbs_overlap(obb_in_world(zero[a], *boxes[a]),
                                                 obb_in_world(zero[b], *boxes[b])):
            print("warning: %s and %s overlap at the zero pose" % (a, b))
    if print_only:
        return
    os.makedirs(mesh_dir, exist_ok=True)
    for name in LINKS:
        write_binary_stl(os.path.join(mesh_dir, name + ".stl"), name, meshes[name])
    write_urdf(os.path.join(out_dir, "rv2fq.urdf"), boxes)
    write_srdf(os.path.join(out_dir, "rv2fq.srdf"), pairs)
    print("wrote", os.path.relpath(out_dir, root))


if __name__ == "__main__":
    main()
