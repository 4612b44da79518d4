#!/usr/bin/env python3
"""Writes bracket.stl: the bundled example, made here (no third-party data).

A 40 x 30 x 8 plate with a through bore (r = 6), tessellated the way
CAD exporters do it: planar faces fanned from their corners onto the circle polygons, which
gives long slivers (min angles well under 1 degree), and cylinder walls as long thin quads.
ASCII STL with one solid per CAD face group (snappyHexMesh patches). Like real exports it is
a little dirty: one face repeated with flipped orientation and one face collapsed to a point.
Usage: python3 make_bracket.py [out.stl]
"""
import math
import sys

SEG = 48          # segments on the bore circle
W, D, H = 40.0, 30.0, 8.0
CX, CY, R = 20.0, 15.0, 6.0


def circle(z, r=R, cx=CX, cy=CY, n=SEG):
    return [(cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n), z) for k in range(n)]


def ring_to_rect(z, up):
    """Annulus between the plate rectangle and the bore circle, CAD-style fans from corners."""
    c = circle(z)
    corners = [(W, D, z), (0.0, D, z), (0.0, 0.0, z), (W, 0.0, z)]  # quadrants 0..3 by angle
    tris = []
    q = SEG // 4
    for k in range(SEG):
        corner = corners[(k // q) % 4]
        tris.append((corner, c[k], c[(k + 1) % SEG]))
    for i in range(4):  # the four triangles between consecutive corners and the quadrant point
        tris.append((corners[(i + 1) % 4], corners[i], c[((i + 1) * q) % SEG]))
    # orientation: counter-clockwise seen from +z for the top (up), clockwise for the bottom
    return [t if up else (t[0], t[2], t[1]) for t in tris]


def fix_top(tris):
    # corner fans above were built clockwise seen from +z; flip them for the top face
    return [(t[0], t[2], t[1]) for t in tris]


def walls():
    out = []
    box = [(0.0, 0.0), (W, 0.0), (W, D), (0.0, D)]
    for i in range(4):
        (x0, y0), (x1, y1) = box[i], box[(i + 1) % 4]
        a, b, c, d = (x0, y0, 0.0), (x1, y1, 0.0), (x1, y1, H), (x0, y0, H)
        out += [(a, b, c), (a, c, d)]
    return out


def bore():
    lo, hi = circle(0.0), circle(H)
    out = []
    for k in range(SEG):
        k1 = (k + 1) % SEG
        # inward-facing cylinder wall (the hole): normal points towards the axis
        out += [(lo[k], hi[k1], lo[k1]), (lo[k], hi[k], hi[k1])]
    return out


def normal(t):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    n = (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)
    length = math.sqrt(sum(x * x for x in n)) or 1.0
    return tuple(x / length for x in n)


def solid(name, tris):
    lines = ["solid " + name]
    for t in tris:
        lines.append("  facet normal %.9e %.9e %.9e" % normal(t))
        lines.append("    outer loop")
        for p in t:
            lines.append("      vertex %.9e %.9e %.9e" % p)
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid " + name)
    return "\n".join(lines) + "\n"


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "bracket.stl"
    top = fix_top(ring_to_rect(H, True))
    bottom = fix_top(ring_to_rect(0.0, False))
    sides = walls()
    hole = bore()
    # the dirt of a real export: a repeated face (flipped) and a face collapsed to one point
    top.append((top[3][0], top[3][2], top[3][1]))
    p = sides[0][0]
    sides.append((p, p, p))
    with open(out, "w") as f:
        f.write(solid("top", top) + solid("bottom", bottom) + solid("sides", sides) + solid("bore", hole))


if __name__ == "__main__":
    main()
