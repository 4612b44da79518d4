#!/usr/bin/env python3
"""Render a face-coloured ASCII PLY (bench/blend_picture's output), or an STL in grey, to a PNG,
standard library only.

Orthographic view from --view (the direction from the part towards the camera), z-buffer,
flat two-sided Lambert shading times the face colour (red green blue; grey when absent), white
background, --ss x --ss supersampling, PNG written with zlib + struct. --zoom/--at make close-ups
(--at: the point put at the centre), --edges draws the triangle edges.

  python3 scripts/render_ply.py in.ply out.png [--size 1000] [--view 1,-1.4,0.9] [--up 0,0,1] [--ss 2]
                                [--zoom 1] [--at x,y,z] [--edges]
(write a vector with a leading minus as --view=-1,-1,0.8). docs/images/blends_*.png: see
bench/blend_picture.cpp. docs/images/block_sharp.png: `bash examples/run.sh`, then
  python3 scripts/render_ply.py examples/out/filleted_block_sharp.stl docs/images/block_sharp.png --size 800 --edges
"""
import argparse
import array
import math
import struct
import sys
import zlib


def read_ply(path):
    with open(path, "rb") as fh:
        data = fh.read()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        sys.exit(f"{path}: not a PLY file")
    header = data[:end].decode("ascii", "replace").splitlines()
    body = data[data.index(b"\n", end) + 1:].decode("ascii").split("\n")
    elements = []  # [name, count, [property names]]
    for line in header:
        w = line.split()
        if not w:
            continue
        if w[0] == "format" and w[1] != "ascii":
            sys.exit(f"{path}: only ASCII PLY is supported (format {w[1]})")
        if w[0] == "element":
            elements.append([w[1], int(w[2]), []])
        elif w[0] == "property":
            elements[-1][2].append("@list" if w[1] == "list" else w[-1])
    verts, faces, cols = [], [], []
    row = 0
    for name, count, props in elements:
        lines = body[row:row + count]
        row += count
        if name == "vertex":
            ix, iy, iz = props.index("x"), props.index("y"), props.index("z")
            for ln in lines:
                t = ln.split()
                verts.append((float(t[ix]), float(t[iy]), float(t[iz])))
        elif name == "face":
            li = props.index("@list")
            rest = props[li + 1:]
            rgb = [rest.index(c) if c in rest else -1 for c in ("red", "green", "blue")]
            for ln in lines:
                t = ln.split()
                n = int(t[li])
                idx = [int(v) for v in t[li + 1:li + 1 + n]]
                s = t[li + 1 + n:]
                col = tuple(int(s[k]) for k in rgb) if min(rgb) >= 0 else (200, 200, 200)
                for k in range(1, n - 1):  # fan-triangulate polygons
                    faces.append((idx[0], idx[k], idx[k + 1]))
                    cols.append(col)
    return verts, faces, cols


def norm(v):
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) or 1.0
    return (v[0] / n, v[1] / n, v[2] / n)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def render(verts, faces, cols, size, view, up, ss, zoom=1.0, at=None, edges=False):
    d = norm(view)                      # towards the camera
    if abs(dot(d, norm(up))) > 0.99:    # looking along `up`: pick another
        up = (0, 1, 0) if abs(d[1]) < 0.9 else (1, 0, 0)
    right = norm(cross((-d[0], -d[1], -d[2]), up))
    upv = cross(right, (-d[0], -d[1], -d[2]))
    light = norm(tuple(d[k] + 0.35 * upv[k] + 0.15 * right[k] for k in range(3)))  # a headlight, a bit above
    sx = [dot(p, right) for p in verts]
    sy = [dot(p, upv) for p in verts]
    sz = [dot(p, d) for p in verts]
    x0, x1, y0, y1 = min(sx), max(sx), min(sy), max(sy)
    W = H = size * ss
    scale = 0.94 * zoom * W / max(x1 - x0, y1 - y0, 1e-30)
    cx, cy = ((x0 + x1) / 2, (y0 + y1) / 2) if at is None else (dot(at, right), dot(at, upv))
    ox, oy = W / 2 - scale * cx, H / 2 + scale * cy
    px = [ox + scale * x for x in sx]
    py = [oy - scale * y for y in sy]   # image rows grow downwards
    zbuf = array.array("d", [-1e300]) * (W * H)
    fbuf = array.array("i", [-1]) * (W * H)
    shade = []
    for fi, (a, b, c) in enumerate(faces):
        pa, pb, pc = verts[a], verts[b], verts[c]
        n = cross(tuple(pb[k] - pa[k] for k in range(3)), tuple(pc[k] - pa[k] for k in range(3)))
        s = 0.3 + 0.7 * abs(dot(norm(n), light))
        shade.append(tuple(min(255, int(s * ch + 0.5)) for ch in cols[fi]))
        xa, ya, xb, yb, xc, yc = px[a], py[a], px[b], py[b], px[c], py[c]
        det = (xb - xa) * (yc - ya) - (xc - xa) * (yb - ya)
        if abs(det) < 1e-12:
            continue
        za, zb, zc = sz[a], sz[b], sz[c]
        # depth plane z = za + gx (x - xa) + gy (y - ya)
        gx = ((zb - za) * (yc - ya) - (zc - za) * (yb - ya)) / det
        gy = ((zc - za) * (xb - xa) - (zb - za) * (xc - xa)) / det
        sides = ((xa, ya, xb, yb), (xb, yb, xc, yc), (xc, yc, xa, ya))
        r0 = max(0, int(math.ceil(min(ya, yb, yc) - 0.5)))
        r1 = min(H - 1, int(math.floor(max(ya, yb, yc) - 0.5)))
        for r in range(r0, r1 + 1):
            y = r + 0.5
            lo, hi = 1e300, -1e300
            for ex0, ey0, ex1, ey1 in sides:
                if (ey0 <= y < ey1) or (ey1 <= y < ey0):
                    x = ex0 + (y - ey0) * (ex1 - ex0) / (ey1 - ey0)
                    lo, hi = min(lo, x), max(hi, x)
            c0 = max(0, int(math.ceil(lo - 0.5)))
            c1 = min(W - 1, int(math.ceil(hi - 0.5)) - 1)
            if c1 < c0:
                continue
            z = za + gx * (c0 + 0.5 - xa) + gy * (y - ya)
            base = r * W
            for i in range(base + c0, base + c1 + 1):
                if z > zbuf[i]:
                    zbuf[i] = z
                    fbuf[i] = fi
                z += gx
    # Box-filter ss x ss blocks into the output image (white background).
    if edges:  # a sub-pixel whose right or lower neighbour shows another face gets the dark colour
        n = len(shade)
        for i in range(W * H - W - 1):
            f = fbuf[i]
            if f >= 0 and (fbuf[i + 1] != f or fbuf[i + W] != f):
                fbuf[i] = f + n
        shade += [tuple(int(0.45 * ch) for ch in col) for col in shade]
    shade.append((255, 255, 255))  # index -1: the background
    out = bytearray()
    inv = 1.0 / (ss * ss)
    for r in range(size):
        out.append(0)  # PNG filter type None
        rows = [fbuf[(r * ss + k) * W:(r * ss + k + 1) * W] for k in range(ss)]
        for c in range(size):
            rs = gs = bs = 0
            for row in rows:
                for f in row[c * ss:(c + 1) * ss]:
                    col = shade[f]
                    rs += col[0]
                    gs += col[1]
                    bs += col[2]
            out += bytes((int(rs * inv + 0.5), int(gs * inv + 0.5), int(bs * inv + 0.5)))
    return out


def write_png(path, width, height, raw):
    def chunk(tag, payload):
        return struct.pack(">I", len(payload)) + tag + payload + struct.pack(">I", zlib.crc32(tag + payload) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as fh:
        fh.write(png)


def vec(text):
    v = tuple(float(x) for x in text.split(","))
    if len(v) != 3:
        raise argparse.ArgumentTypeError("expected x,y,z")
    return v


def read_stl(path):
    """An STL (ASCII or binary) as grey triangles, vertices welded by exact position."""
    with open(path, "rb") as fh:
        data = fh.read()
    tris = []
    if data[:5] == b"solid" and b"facet" in data[:512]:
        cur = []
        for line in data.decode("ascii", "replace").splitlines():
            w = line.split()
            if w and w[0] == "vertex":
                cur.append((float(w[1]), float(w[2]), float(w[3])))
                if len(cur) == 3:
                    tris.append(cur)
                    cur = []
    else:
        if len(data) < 84:
            sys.exit(f"{path}: not an STL file")
        n = struct.unpack("<I", data[80:84])[0]
        if len(data) < 84 + 50 * n:
            sys.exit(f"{path}: truncated binary STL")
        for i in range(n):
            v = struct.unpack("<12f", data[84 + 50 * i:84 + 50 * i + 48])
            tris.append([v[3:6], v[6:9], v[9:12]])
    index, verts, faces = {}, [], []
    for t in tris:
        ids = []
        for p in t:
            if p not in index:
                index[p] = len(verts)
                verts.append(p)
            ids.append(index[p])
        faces.append(tuple(ids))
    return verts, faces, [(200, 200, 200)] * len(faces)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ply")
    ap.add_argument("png")
    ap.add_argument("--size", type=int, default=1000, help="image width and height in pixels")
    ap.add_argument("--view", type=vec, default=(1, -1.4, 0.9), help="direction from the part to the camera")
    ap.add_argument("--up", type=vec, default=(0, 0, 1), help="world direction shown upwards")
    ap.add_argument("--ss", type=int, default=2, help="supersampling factor (1 = no anti-aliasing)")
    ap.add_argument("--zoom", type=float, default=1.0, help="magnification (1 = the whole part fits)")
    ap.add_argument("--at", type=vec, default=None, help="world point at the image centre (default: the part's)")
    ap.add_argument("--edges", action="store_true", help="draw triangle edges")
    a = ap.parse_args()
    verts, faces, cols = read_stl(a.ply) if a.ply.lower().endswith(".stl") else read_ply(a.ply)
    if not faces:
        sys.exit(f"{a.ply}: no faces")
    write_png(a.png, a.size, a.size, render(verts, faces, cols, a.size, a.view, a.up, max(1, a.ss),
                                                     a.zoom, a.at, a.edges))


if __name__ == "__main__":
    main()
