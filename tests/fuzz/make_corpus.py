#!/usr/bin/env python3
"""Writes the tiny seed files of the reader fuzzers into corpus/<format>/ (committed; rerun to
regenerate). Each seed exercises a feature: regions, polygons, binary encodings, extra props."""
import gzip, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))

def put(fmt, name, data):
    d = os.path.join(HERE, "corpus", fmt)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())

TRIS = [(0, 0, 0, 1, 0, 0, 0, 1, 0), (1, 0, 0, 1, 1, 0, 0, 1, 0)]

def binary_stl(header):
    out = header.ljust(80, b" ") + struct.pack("<I", len(TRIS))
    for t in TRIS:
        out += struct.pack("<3f", 0, 0, 1) + struct.pack("<9f", *t) + b"\0\0"
    return out

def ascii_stl():
    s = ""
    for name, t in (("inlet", TRIS[0]), ("wall", TRIS[1])):
        s += f"solid {name}\n facet normal 0 0 1\n  outer loop\n"
        for k in range(3):
            s += "   vertex %g %g %g\n" % t[3 * k:3 * k + 3]
        s += "  endloop\n endfacet\nendsolid %s\n" % name
    return s

OBJ = ("# seed\nmtllib a.mtl\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nvt 0 0\nvn 0 0 1\n"
       "g body\nusemtl red\ns 1\nf 4/1/1 5/1/1 6/1/1 1/1/1 2/1/1 3/1/1\no lid\nf -1//1 -2//1 -3//1\nf 1 2 3\n")
OFF = "OFF\n# seed\n4 2 0\n0 0 0\n1 0 0\n1 1 0.5\n0 1 0\n4 0 1 2 3\n3 0 2 3\n"
COFF = "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 1 1 1\n"

PLY_HEAD = ("ply\nformat {enc} 1.0\ncomment region 0 hull\nelement vertex 4\nproperty float x\n"
            "property float y\nproperty float z\nproperty list uchar float extra\nelement face 2\n"
            "property list uchar int vertex_indices\nproperty int region\nend_header\n")
VERTS = [(0, 0, 0), (1, 0, 0), (1, 1, 0.5), (0, 1, 0)]
FACES = [((0, 1, 2, 3), 0), ((0, 2, 3), 1)]

def ply_binary(order):
    out = PLY_HEAD.format(enc="binary_little_endian" if order == "<" else "binary_big_endian").encode()
    for v in VERTS:
        out += struct.pack(order + "3fBf", *v, 1, 2.5)
    for ids, r in FACES:
        out += struct.pack(order + "B%dii" % len(ids), len(ids), *ids, r)
    return out

def ply_ascii():
    s = PLY_HEAD.format(enc="ascii")
    for v in VERTS:
        s += "%g %g %g 1 2.5\n" % v
    for ids, r in FACES:
        s += "%d %s %d\n" % (len(ids), " ".join(map(str, ids)), r)
    return s

put("stl", "ascii_two_solids.stl", ascii_stl())
put("stl", "binary.stl", binary_stl(b"meshprep seed"))
put("stl", "binary_solid_header.stl", binary_stl(b"solid but binary"))
put("obj", "groups_polygons.obj", OBJ)
# Latin-1 names (not valid UTF-8), as CAD exports write them: read as Latin-1, never a crash.
put("stl", "latin1_solid.stl", b"solid Geh\xe4use\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
    b"vertex 0 1 0\nendloop\nendfacet\nendsolid Geh\xe4use\n")
put("obj", "latin1_group.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\ng B\xfcro\nf 1 2 3\n")
put("off", "quad.off", OFF)
put("off", "coff.off", COFF)
put("ply", "ascii.ply", ply_ascii())
put("ply", "little.ply", ply_binary("<"))
put("ply", "big.ply", ply_binary(">"))
# gz: the first byte selects the inner format (0 stl, 1 obj, 2 ply, 3 off).
put("gz", "stl.gz", b"\0" + gzip.compress(ascii_stl().encode(), mtime=0))
put("gz", "obj.gz", b"\1" + gzip.compress(OBJ.encode(), mtime=0))
put("gz", "ply.gz", b"\2" + gzip.compress(ply_binary("<"), mtime=0))
put("gz", "off.gz", b"\3" + gzip.compress(OFF.encode(), mtime=0))
