"""Shared by the asset generators (gen_rv2fq_meshes.py, gen_arm7_meshes.py): one binary STL
writer, so that every generated mesh has the same layout."""

import math
import struct


def write_binary_stl(path, header, tris):
    """Triangles (a, b, c) of 3-tuples, counter-clockwise from outside; facet normals from the
    winding; `header` (ASCII) is cut or padded to the format's 80 bytes."""
    with open(path, "wb") as f:
        f.write(header.encode("ascii")[:80].ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            length = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<3f", *[x / length for x in n]))
            for p in (a, b, c):
                f.write(struct.pack("<3f", *p))
            f.write(struct.pack("<H", 0))
