#!/usr/bin/env python3
"""Writes the non-convex obstacles of assets/scenes/meshes.yaml as Wavefront OBJ files.

  u_closed.obj  a U-shaped prism, 0.3 x 0.3 x 0.2 m, watertight and outward-oriented: a solid
  u_open.obj    the same U without its top face: a surface only (nothing is inside it)

Both are centred on the origin (the scene places them). Deterministic; run from anywhere:
  scripts/gen_mesh_scene.py
"""
import os

# The U's outline (counter-clockwise seen from +z) in units of 0.1 m, split where the cap's
# pieces meet it, so that every edge is shared by exactly two triangles.
OUTLINE = [(0, 0), (3, 0), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3), (0, 1)]
# The cap: the bottom bar fanned from (0, 0), then the two arms.
CAP = [(0, 1, 2), (0, 2, 5), (0, 5, 6), (0, 6, 9), (9, 6, 7), (9, 7, 8), (5, 2, 3), (5, 3, 4)]


def u_prism(closed):
    n = len(OUTLINE)
    verts = [(0.1 * (x - 1.5), 0.1 * (y - 1.5), 0.1 * (z - 1.0))
             for z in (0, 2) for (x, y) in OUTLINE]
    faces = []
    for i in range(n):  # walls, outward for a counter-clockwise outline
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    for a, b, c in CAP:
        faces.append((a, c, b))  # bottom, facing -z
        if closed:
            faces.append((n + a, n + b, n + c))  # top, facing +z
    return verts, faces


def write_obj(path, verts, faces, comment):
    with open(path, "w") as f:
        f.write("# %s (scripts/gen_mesh_scene.py)\n" % comment)
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % v)
        for a, b, c in faces:
            f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))


def main():
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets", "scenes",
                       "meshes")
    os.makedirs(out, exist_ok=True)
    write_obj(os.path.join(out, "u_closed.obj"), *u_prism(True), "U prism, closed: a solid")
    write_obj(os.path.join(out, "u_open.obj"), *u_prism(False), "U prism without its top: a surface")


if __name__ == "__main__":
    main()
