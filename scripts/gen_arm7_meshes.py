#!/usr/bin/env python3
"""Generates the arm7 robot description in assets/robots/arm7/ (python3 stdlib only).

arm7 is manipcd's second robot, written for tests and as an example of a ROS-style package: a
simple 7-joint revolute arm (roll-pitch-roll-pitch-roll-pitch-roll, all axes on one vertical line
at the zero pose) with our own round dimensions. Unlike the RV-2F-Q (whose URDF gives collision
boxes), every link's <collision> here is a mesh named by a package:// URI, so the loader resolves
the package and fits each link's OBB to the mesh vertices.

Writes, from the one table below:
  meshes/<link>.stl  binary STL link meshes made of cylinders and boxes (outward, CCW faces)
  arm7.urdf          joints, and per link a <visual> and a <collision> naming the same mesh
  arm7.srdf          <disable_collisions> for the adjacent pairs (links sharing a joint, whose
                     housings overlap at the joint by construction)
  assets/trajectories/arm7_shelf.csv
                     the default trajectory of assets/scenes/arm7_shelf.yaml: reach into the
                     shelf's middle compartment (free), lift the gripper into the board above
                     (colliding), back out, swing into the left side panel (colliding), home

Run from the repository root:  python3 scripts/gen_arm7_meshes.py [--print-only]
The output is deterministic.
"""

import math
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import meshgen  # noqa: E402

PACKAGE = "arm7"

# name, parent, child, origin z in the parent frame (m), axis, limit (deg, symmetric)
JOINTS = [
    ("j1", "base_link", "link1", 0.12, "z", 170),
    ("j2", "link1", "link2", 0.18, "y", 120),
    ("j3", "link2", "link3", 0.20, "z", 170),
    ("j4", "link3", "link4", 0.20, "y", 120),
    ("j5", "link4", "link5", 0.19, "z", 170),
    ("j6", "link5", "link6", 0.19, "y", 120),
    ("j7", "link6", "link7", 0.08, "z", 175),
]
AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
LINKS = ["base_link"] + [j[2] for j in JOINTS]


def cylinder(axis, centre, radius, lo, hi, segments=16):
    """Closed cylinder along `axis` through `centre`, from lo to hi along the axis."""
    perm = {"x": (1, 2, 0), "y": (2, 0, 1), "z": (0, 1, 2)}[axis]

    def point(u, v, w):
        p = [0.0, 0.0, 0.0]
        p[perm[0]], p[perm[1]], p[perm[2]] = u, v, w
        return tuple(p[i] + centre[i] for i in range(3))

    ring = [(round(radius * math.cos(2 * math.pi * k / segments), 12),
             round(radius * math.sin(2 * math.pi * k / segments), 12)) for k in range(segments)]
    tris = []
    bottom, top = point(0, 0, lo), point(0, 0, hi)
    for k in range(segments):
        (u0, v0), (u1, v1) = ring[k], ring[(k + 1) % segments]
        b0, b1, t0, t1 = point(u0, v0, lo), point(u1, v1, lo), point(u0, v0, hi), point(u1, v1, hi)
        tris += [(b0, b1, t1), (b0, t1, t0), (top, t0, t1), (bottom, b1, b0)]
    return tris


def box(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    c = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    tris = []
    for a, b, cc, d in [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5),
                        (3, 0, 4, 7)]:
        tris += [(c[a], c[b], c[cc]), (c[a], c[cc], c[d])]
    return tris


# Link shapes in the link frame (origin on the parent joint's axis). Roll links are tubes along z
# that end in the housing of the next (pitch) joint, a cylinder along y; pitch links start with a
# hub on their own joint axis.
def link_primitives():
    return {
        "base_link": [cylinder("z", (0, 0, 0), 0.080, 0.000, 0.120)],
        "link1": [cylinder("z", (0, 0, 0), 0.060, 0.000, 0.150),
                  cylinder("y", (0, 0, 0.18), 0.060, -0.065, 0.065)],
        "link2": [cylinder("y", (0, 0, 0), 0.055, -0.055, 0.055),
                  cylinder("z", (0, 0, 0), 0.055, 0.040, 0.200)],
        "link3": [cylinder("z", (0, 0, 0), 0.055, 0.000, 0.160),
                  cylinder("y", (0, 0, 0.20), 0.055, -0.060, 0.060)],
        "link4": [cylinder("y", (0, 0, 0), 0.050, -0.050, 0.050),
                  cylinder("z", (0, 0, 0), 0.050, 0.040, 0.190)],
        "link5": [cylinder("z", (0, 0, 0), 0.050, 0.000, 0.150),
                  cylinder("y", (0, 0, 0.19), 0.050, -0.055, 0.055)],
        "link6": [cylinder("y", (0, 0, 0), 0.045, -0.045, 0.045),
                  cylinder("z", (0, 0, 0), 0.045, 0.030, 0.080)],
        # Flange plus a two-finger gripper body, so the last OBB is not a thin disc.
        "link7": [cylinder("z", (0, 0, 0), 0.040, 0.000, 0.020),
                  box((-0.025, -0.060, 0.020), (0.025, 0.060, 0.060)),
                  box((-0.015, -0.055, 0.060), (0.015, -0.035, 0.110)),
                  box((-0.015, 0.035, 0.060), (0.015, 0.055, 0.110))],
    }


def write_binary_stl(path, name, tris):
    meshgen.write_binary_stl(path, "manipcd arm7 %s (scripts/gen_arm7_meshes.py)" % name, tris)


def urdf_text():
    out = ['<?xml version="1.0"?>',
           "<!-- arm7: manipcd's own 7-joint test arm, generated by scripts/gen_arm7_meshes.py.",
           "     Do not edit by hand. Collision geometry is the link meshes (package://arm7/...);",
           "     manipcd fits one enclosing OBB per link to them. -->",
           '<robot name="arm7">']
    for link in LINKS:
        uri = "package://%s/meshes/%s.stl" % (PACKAGE, link)
        out += ['  <link name="%s">' % link,
                '    <visual><geometry><mesh filename="%s"/></geometry></visual>' % uri,
                '    <collision><geometry><mesh filename="%s"/></geometry></collision>' % uri,
                "  </link>"]
    out += ['  <link name="tool0"/>']
    for name, parent, child, z, axis, limit in JOINTS:
        lim = math.radians(limit)
        out += ['  <joint name="%s" type="revolute">' % name,
                '    <parent link="%s"/>' % parent,
                '    <child link="%s"/>' % child,
                '    <origin xyz="0 0 %g" rpy="0 0 0"/>' % z,
                '    <axis xyz="%d %d %d"/>' % AXES[axis],
                '    <limit lower="%.6f" upper="%.6f" effort="10" velocity="2"/>' % (-lim, lim),
                "  </joint>"]
    out += ['  <joint name="flange_to_tool0" type="fixed">',
            '    <parent link="link7"/>', '    <child link="tool0"/>',
            '    <origin xyz="0 0 0.11" rpy="0 0 0"/>', "  </joint>", "</robot>", ""]
    return "\n".join(out)


def srdf_text():
    out = ['<?xml version="1.0"?>',
           "<!-- Semantic description of arm7 (MoveIt SRDF convention), generated by",
           "     scripts/gen_arm7_meshes.py. Adjacent links share a joint and their housings",
           "     overlap there by construction; every other pair is checked. -->",
           '<robot name="arm7">',
           '  <group name="manipulator">',
           '    <chain base_link="base_link" tip_link="tool0"/>',
           "  </group>",
           '  <group_state name="zero" group="manipulator">']
    out += ['    <joint name="%s" value="0"/>' % j[0] for j in JOINTS]
    out += ["  </group_state>"]
    out += ['  <disable_collisions link1="%s" link2="%s" reason="Adjacent"/>' % (j[1], j[2])
            for j in JOINTS]
    out += ["</robot>", ""]
    return "\n".join(out)


# Planar inverse kinematics of the pitch joints (j2, j4, j6) with j1 = j3 = j5 = 0: the tool point
# (tool0) at (x, z) in the arm's plane with the hand at `hand` degrees from vertical. Used only to
# place the trajectory's waypoints.
SHOULDER_Z = 0.12 + 0.18
UPPER, FORE, HAND = 0.20 + 0.20, 0.19 + 0.19, 0.08 + 0.11


def pitch_ik(x, z, hand):
    a3 = math.radians(hand)
    wx, wz = x - HAND * math.sin(a3), z - SHOULDER_Z - HAND * math.cos(a3)
    d2 = wx * wx + wz * wz
    c = (d2 - UPPER * UPPER - FORE * FORE) / (2 * UPPER * FORE)
    assert -1.0 <= c <= 1.0, "waypoint out of reach"
    t4 = math.acos(c)  # elbow bent forward
    a1 = math.atan2(wx, wz) - math.atan2(FORE * math.sin(t4), UPPER + FORE * math.cos(t4))
    return math.degrees(a1), math.degrees(t4), math.degrees(a3 - a1 - t4)


def waypoint(j1, x, z, hand, j7=0.0):
    t2, t4, t6 = pitch_ik(x, z, hand)
    return (j1, t2, 0.0, t4, 0.0, t6, j7)


# The shelf (assets/scenes/arm7_shelf.yaml) stands in front at x = 0.55 .. 0.85 with boards at
# z = 0.45, 0.75, 1.05 and side panels at y = +-0.41.
WAYPOINTS = [
    (0, 0, 0, 0, 0, 0, 0),                 # home, straight up
    waypoint(0, 0.52, 0.60, 90),           # in front of the middle compartment
    waypoint(0, 0.72, 0.60, 90, 90),       # hand inside, fingers vertical: free
    waypoint(0, 0.72, 0.80, 90, 90),       # lifted into the board at z = 0.75: colliding
    waypoint(0, 0.50, 0.65, 90),           # back out
    waypoint(40, 0.75, 0.60, 70),          # swung left through the side panel: colliding
    (0, 0, 0, 0, 0, 0, 0),                 # home
]
STEPS = 100


def trajectory_text():
    segments = len(WAYPOINTS) - 1
    rows = []
    for k in range(STEPS):
        s = k * segments / (STEPS - 1)
        i = min(int(s), segments - 1)
        w = 0.5 - 0.5 * math.cos(math.pi * (s - i))  # cosine blend: rest at every waypoint
        a, b = WAYPOINTS[i], WAYPOINTS[i + 1]
        rows.append(",".join("%.6f" % (a[j] + w * (b[j] - a[j])) for j in range(7)))
    header = ",".join("%s[deg]" % j[0] for j in JOINTS)
    return ("# arm7_shelf default trajectory: %d steps, generated by scripts/gen_arm7_meshes.py\n"
            % STEPS) + header + "\n" + "\n".join(rows) + "\n"


def main():
    print_only = "--print-only" in sys.argv[1:]
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out_dir = os.path.join(root, "assets", "robots", PACKAGE)
    prims = link_primitives()
    for link in LINKS:
        tris = [t for p in prims[link] for t in p]
        pts = [p for t in tris for p in t]
        lo = [min(p[i] for p in pts) for i in range(3)]
        hi = [max(p[i] for p in pts) for i in range(3)]
        print("%-9s %4d triangles, bounds %s .. %s" % (
            link, len(tris), " ".join("%.3f" % x for x in lo), " ".join("%.3f" % x for x in hi)))
        if not print_only:
            os.makedirs(os.path.join(out_dir, "meshes"), exist_ok=True)
            write_binary_stl(os.path.join(out_dir, "meshes", link + ".stl"), link, tris)
    if not print_only:
        with open(os.path.join(out_dir, "arm7.urdf"), "w") as f:
            f.write(urdf_text())
        with open(os.path.join(out_dir, "arm7.srdf"), "w") as f:
            f.write(srdf_text())
        with open(os.path.join(root, "assets", "trajectories", "arm7_shelf.csv"), "w") as f:
            f.write(trajectory_text())
        print("wrote %s" % os.path.relpath(out_dir, root))


if __name__ == "__main__":
    main()
