#!/usr/bin/env python3
"""Writes filleted_block.stl: the bundled filleted part, made here (no third-party data).

A 40 x 30 x 12 block whose 12 edges are rounded with r = 3 (the Minkowski sum of a box with a
ball: exact quarter-cylinder fillets, sphere-octant corners), tessellated the way CAD exporters
do a fillet: a regular polygon of 6 segments per quarter (OpenSCAD's $fn = 24) along the edge,
the flat faces as a coarse grid. Binary STL. Its blends have known radii and normals, so the main example
job (clean -> features -> resample_blends -> remesh) can be judged against the exact surface.
Usage: python3 make_filleted_block.py [out.stl]
"""
import math
import struct
import sys

HALF = (17.0, 12.0, 3.0)   # inner box half extents; grown by R to 40 x 30 x 12
R = 3.0
K = 6                      # fillet segments per quarter
FLAT = 3.0                 # flat grid spacing


def axis_samples(a):
    """Coordinates along one axis: fillet samples with uniform profile angles, then the flat."""
    m = max(1, round(2 * a / FLAT))
    g = [-a - R * math.tan(math.pi / 4 * j / K) for j in range(K, 0, -1)]
    g += [-a + 2 * a * j / m for j in range(m + 1)]
    g += [a + R * math.tan(math.pi / 4 * j / K) for j in range(1, K + 1)]
    g[0], g[-1] = -(a + R), a + R
    return g


def surface_point(p):
    c = [min(max(p[d], -HALF[d]), HALF[d]) for d in range(3)]
    v = [p[d] - c[d] for d in range(3)]
    n = math.sqrt(sum(x * x for x in v))
    return tuple(c[d] + R * v[d] / n for d in range(3))


def triangles():
    out = []
    for axis in range(3):
        ua, va = (axis + 1) % 3, (axis + 2) % 3
        gu, gv = axis_samples(HALF[ua]), axis_samples(HALF[va])
        for sign in (-1, 1):
            def point(i, j):
                p = [0.0, 0.0, 0.0]
                p[axis], p[ua], p[va] = sign * (HALF[axis] + R), gu[i], gv[j]
                return surface_point(p)
            for i in range(len(gu) - 1):
                for j in range(len(gv) - 1):
                    q = [point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)]
                    if sign > 0:
                        out += [(q[0], q[1], q[2]), (q[0], q[2], q[3])]
                    else:
                        out += [(q[0], q[2], q[1]), (q[0], q[3], q[2])]
    return out


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "filleted_block.stl"
    tris = triangles()
    with open(path, "wb") as f:
        f.write(b"filleted_block 40x30x12, r 3 fillets (examples/make_filleted_block.py)".ljust(80, b" ")[:80])
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            u = [b[d] - a[d] for d in range(3)]
            v = [c[d] - a[d] for d in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            length = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<12fH", *(x / length for x in n), *a, *b, *c, 0))


if __name__ == "__main__":
    main()
