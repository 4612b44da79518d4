// Exact kernels of the CSG primitives in their own frame: inside intervals along a line with
// outward normals, and closest surface points. See extract/csg_dexel.h for the exactness notes.
#include "pipeline/extract/csg/detail.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshprep::csg_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 unit(const Vec3& v) {
  const double l = v.norm();
  return l > 0 ? v / l : Vec3(0, 0, 0);
}

// Any unit vector perpendicular to the unit vector w.
Vec3 perpendicular(const Vec3& w) {
  const Vec3 a = std::abs(w[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return unit(OpenMesh::cross(w, a));
}

// Tracks the intersection of convex constraints along a line: the latest entry and the
// earliest exit with their normals.
struct Clip {
  double t0 = -kInf, t1 = kInf;
  Vec3 n0{0, 0, 0}, n1{0, 0, 0};
  bool empty = false;
  void enter(double t, const Vec3& n) {
    if (t > t0) t0 = t, n0 = n;
  }
  void leave(double t, const Vec3& n) {
    if (t < t1) t1 = t, n1 = n;
  }
  // Constraint lo <= o + t d <= hi along one coordinate (normals -e / +e given). A line inside
  // a face plane (d == 0, o == lo or hi) follows TriDexel::inside's convention for a point on a
  // crossing (inside on a leaving face, outside on an entering one): lo < o <= hi, so grid
  // vertices on a grid-aligned face read the same from all three lines through them.
  void slab(double o, double d, double lo, double hi, const Vec3& e) {
    if (d == 0) {
      if (o <= lo || o > hi) empty = true;
      return;
    }
    const double ta = (lo - o) / d, tb = (hi - o) / d;
    if (d > 0) enter(ta, -e), leave(tb, e);
    else enter(tb, e), leave(ta, -e);
  }
  void emit(std::vector<Ival>& out) const {
    if (!empty && t0 < t1 && std::isfinite(t0) && std::isfinite(t1)) out.push_back({{t0, n0, -1}, {t1, n1, -1}});
  }
};

// |m0 + t dm|^2 <= r^2 for the component dm of the direction (stable: around the nearest point).
// Returns false when empty; sets t0 <= t1 (infinite when dm == 0 and inside).
bool radial_interval(const Vec3& m0, const Vec3& dm, double r, double& t0, double& t1) {
  const double dd = dm.sqrnorm();
  if (!(dd > 0)) {
    if (m0.sqrnorm() > r * r) return false;
    t0 = -kInf, t1 = kInf;
    return true;
  }
  const double tc = -OpenMesh::dot(m0, dm) / dd;
  const Vec3 m = m0 + tc * dm;
  const double h2 = (r - m.norm()) * (r + m.norm());
  if (!(h2 > 0)) return false;
  const double half = std::sqrt(h2 / dd);
  t0 = tc - half, t1 = tc + half;
  return true;
}

}  // namespace

void sphere_line(const Vec3& c, double r, const Vec3& o, const Vec3& d, std::vector<Ival>& out) {
  const Vec3 oc = o - c;
  double t0, t1;
  if (!radial_interval(oc, d, r, t0, t1)) return;
  out.push_back({{t0, unit(oc + t0 * d), -1}, {t1, unit(oc + t1 * d), -1}});
}

void box_line(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& d, std::vector<Ival>& out) {
  Clip c;
  for (int a = 0; a < 3; ++a) {
    Vec3 e(0, 0, 0);
    e[a] = 1;
    c.slab(o[a], d[a], lo[a], hi[a], e);
  }
  c.emit(out);
}

namespace {
// Capped cylinder as a Clip (so the capsule can reuse its side interval).
Clip cylinder_clip(const Vec3& a, const Vec3& b, double r, const Vec3& o, const Vec3& d, bool caps) {
  Clip c;
  const Vec3 w = b - a;
  const double len = w.norm();
  const Vec3 wh = w / len;
  const Vec3 oa = o - a;
  const double oz = OpenMesh::dot(oa, wh), dz = OpenMesh::dot(d, wh);
  const Vec3 orad = oa - oz * wh, drad = d - dz * wh;
  double t0, t1;
  if (!radial_interval(orad, drad, r, t0, t1)) {
    c.empty = true;
    return c;
  }
  if (std::isfinite(t0)) c.enter(t0, unit(orad + t0 * drad)), c.leave(t1, unit(orad + t1 * drad));
  if (caps) {
    c.slab(oz, dz, 0, len, wh);
  } else if (dz == 0 && (oz < 0 || oz > len)) {
    c.empty = true;
  } else if (dz != 0) {  // clip to the slab without taking the cap normals as extremes
    const double ta = (0 - oz) / dz, tb = (len - oz) / dz;
    c.t0 = std::max(c.t0, std::min(ta, tb)), c.t1 = std::min(c.t1, std::max(ta, tb));
  }
  return c;
}
}  // namespace

void cylinder_line(const Vec3& a, const Vec3& b, double r, const Vec3& o, const Vec3& d, std::vector<Ival>& out) {
  cylinder_clip(a, b, r, o, d, true).emit(out);
}

void capsule_line(const Vec3& a, const Vec3& b, double r, const Vec3& o, const Vec3& d, std::vector<Ival>& out) {
  // Convex: the union of the side (clipped to the slab), the two end balls is one interval.
  std::vector<Ival> parts;
  parts.reserve(3);
  sphere_line(a, r, o, d, parts);
  if (b != a) {
    sphere_line(b, r, o, d, parts);
    const Clip c = cylinder_clip(a, b, r, o, d, false);
    if (!c.empty && c.t0 < c.t1 && std::isfinite(c.t0) && std::isfinite(c.t1) && c.n0.sqrnorm() > 0)
      parts.push_back({{c.t0, c.n0, -1}, {c.t1, c.n1, -1}});
  }
  if (parts.empty()) return;
  Ival best = parts[0];
  for (const auto& p : parts) {
    if (p.in.t < best.in.t) best.in = p.in;
    if (p.out.t > best.out.t) best.out = p.out;
  }
  out.push_back(best);
}

int real_roots(const double* coef, int deg, double lo, double hi, double* roots) {
  while (deg > 0 && coef[deg] == 0) --deg;
  if (deg <= 0) return 0;
  if (deg == 1) {
    const double x = -coef[0] / coef[1];
    if (x >= lo && x <= hi) return roots[0] = x, 1;
    return 0;
  }
  // Critical points (roots of the derivative) split [lo, hi] into monotone pieces.
  double dcoef[4];
  for (int i = 1; i <= deg; ++i) dcoef[i - 1] = i * coef[i];
  double crit[4];
  const int nc = real_roots(dcoef, deg - 1, lo, hi, crit);
  auto eval = [&](double x) {
    double y = coef[deg];
    for (int i = deg - 1; i >= 0; --i) y = y * x + coef[i];
    return y;
  };
  double knots[6];
  int nk = 0;
  knots[nk++] = lo;
  for (int i = 0; i < nc; ++i) knots[nk++] = crit[i];
  knots[nk++] = hi;
  int n = 0;
  for (int k = 0; k + 1 < nk; ++k) {
    double a = knots[k], b = knots[k + 1];
    double fa = eval(a), fb = eval(b);
    if (fa == 0) {
      if (n == 0 || roots[n - 1] != a) roots[n++] = a;
      continue;
    }
    if (fb == 0) {
      roots[n++] = b;
      continue;
    }
    if ((fa < 0) == (fb < 0)) continue;
    // Bisection to the last bit (monotone piece, one sign change).
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (a + b);
      if (m <= a || m >= b) break;
      const double fm = eval(m);
      if (fm == 0) {
        a = b = m;
        break;
      }
      if ((fm < 0) == (fa < 0)) a = m, fa = fm;
      else b = m;
    }
    roots[n++] = 0.5 * (a + b);
  }
  return n;
}

void torus_line(const Prim& t, const Vec3& o_in, const Vec3& d_in, std::vector<Ival>& out) {
  // Torus frame, unit direction, origin moved to the point of the line nearest the centre.
  const Vec3 oc = o_in - t.p0;
  const Vec3 o0(OpenMesh::dot(oc, t.u), OpenMesh::dot(oc, t.v), OpenMesh::dot(oc, t.w));
  const Vec3 d0(OpenMesh::dot(d_in, t.u), OpenMesh::dot(d_in, t.v), OpenMesh::dot(d_in, t.w));
  const double dl = d0.norm();
  if (!(dl > 0)) return;
  const Vec3 e = d0 / dl;
  const double tshift = -OpenMesh::dot(o0, e);  // in unit-length parameter
  const Vec3 o = o0 + tshift * e;
  const double R = t.r, r = t.r2;
  // Early out: the line misses the bounding sphere.
  if (o.norm() > R + r) return;
  // (|p|^2 + R^2 - r^2)^2 - 4 R^2 (px^2 + py^2), p = o + x e, |e| = 1, o.e = 0.
  const double k = o.sqrnorm() + R * R - r * r;
  const double ex2 = e[0] * e[0] + e[1] * e[1], oe = o[0] * e[0] + o[1] * e[1], ox2 = o[0] * o[0] + o[1] * o[1];
  const double c[5] = {k * k - 4 * R * R * ox2, -8 * R * R * oe, 2 * k - 4 * R * R * ex2, 0, 1};
  const double lim = R + r;  // |x| <= lim on the bounding sphere
  double roots[4];
  const int nroots = real_roots(c, 4, -lim, lim, roots);
  auto tube = [&](double x, Vec3* normal) {  // signed distance to the tube, its gradient
    const Vec3 p = o + x * e;
    const double rho = std::sqrt(p[0] * p[0] + p[1] * p[1]);
    const Vec3 q = rho > 0 ? Vec3(p[0] * R / rho, p[1] * R / rho, 0) : Vec3(R, 0, 0);
    const Vec3 g = p - q;
    const double gl = g.norm();
    if (normal) *normal = gl > 0 ? g / gl : Vec3(0, 0, 1);
    return gl - r;
  };
  auto inside_at = [&](double x) { return tube(x, nullptr) < 0; };
  // Intervals between consecutive roots where the tube distance is negative.
  double prev = -lim;
  bool have_open = false;
  Ival cur;
  auto to_world_hit = [&](double x) {
    Vec3 nl;
    // Newton polish on the tube distance (well conditioned for a transversal crossing).
    for (int it = 0; it < 3; ++it) {
      const double f = tube(x, &nl);
      const double df = OpenMesh::dot(nl, e);
      if (std::abs(df) < 1e-3) break;
      const double step = f / df;
      if (!(std::abs(step) < 1e-6 * (R + r))) break;
      x -= step;
    }
    tube(x, &nl);
    const Vec3 n = nl[0] * t.u + nl[1] * t.v + nl[2] * t.w;
    return Hit{(x + tshift) / dl, n, -1};
  };
  for (int i = 0; i <= nroots; ++i) {
    const double next = i < nroots ? roots[i] : lim;
    if (next > prev) {
      const bool in = inside_at(0.5 * (prev + next));
      if (in && !have_open) cur.in = to_world_hit(prev), have_open = true;
      if (!in && have_open) {
        cur.out = to_world_hit(prev);
        if (cur.out.t > cur.in.t) out.push_back(cur);
        have_open = false;
      }
    }
    prev = next;
  }
  if (have_open) {
    cur.out = to_world_hit(lim);
    if (cur.out.t > cur.in.t) out.push_back(cur);
  }
}

// ---------------------------------------------------------------- closest points

namespace {

SurfacePoint one(const Vec3& p, double sd, const Vec3& n) {
  SurfacePoint s;
  s.p = p, s.sd = sd, s.n[0] = n, s.normals = 1;
  return s;
}

// Closest point on the boundary of the 2D box [lo, hi] in (rho, z) with rho >= 0 and only the
// faces rho = r, z = 0, z = len real (the capped cylinder's meridian section).
SurfacePoint cylinder_closest(const Vec3& a, const Vec3& wh, double len, double r, const Vec3& x) {
  const Vec3 xa = x - a;
  const double z = OpenMesh::dot(xa, wh);
  const Vec3 radv = xa - z * wh;
  const double rho = radv.norm();
  const Vec3 er = rho > 0 ? radv / rho : perpendicular(wh);
  SurfacePoint s;
  const bool out_r = rho > r, out_lo = z < 0, out_hi = z > len;
  if (out_r || out_lo || out_hi) {
    const double pr = std::min(rho, r), pz = std::clamp(z, 0.0, len);
    s.p = a + pz * wh + pr * er;
    s.sd = (x - s.p).norm();
    const double tol = 1e-12 * std::max(r, len);  // level with a face up to rounding
    if (out_r || std::abs(rho - r) <= tol) s.n[s.normals++] = er;
    if (out_lo || std::abs(z) <= tol) s.n[s.normals++] = -wh;
    if ((out_hi || std::abs(z - len) <= tol) && s.normals < 3) s.n[s.normals++] = wh;
    return s;
  }
  const double ds = r - rho, dl = z, dh = len - z;
  const double m = std::min({ds, dl, dh});
  s.sd = -m;
  if (m == ds) s.p = a + z * wh + r * er, s.n[s.normals++] = er;
  else if (m == dl) s.p = a + rho * er, s.n[s.normals++] = -wh;
  else s.p = a + len * wh + rho * er, s.n[s.normals++] = wh;
  // Ties (equidistant faces) give the other normals too.
  if (m == dl && s.n[0] != -wh) s.n[s.normals++] = -wh;
  if (m == dh && s.n[0] != wh && s.normals < 3) s.n[s.normals++] = wh;
  return s;
}

}  // namespace

SurfacePoint cylinder_closest_point(const Vec3& a, const Vec3& b, double r, const Vec3& x) {
  const Vec3 w = b - a;
  const double len = w.norm();
  return cylinder_closest(a, w / len, len, r, x);
}

SurfacePoint local_closest(const Prim& p, const Vec3& x) {
  switch (p.kind) {
    case PrimKind::Sphere: {
      const Vec3 dv = x - p.p0;
      const double l = dv.norm();
      const Vec3 n = l > 0 ? dv / l : Vec3(0, 0, 1);
      return one(p.p0 + p.r * n, l - p.r, n);
    }
    case PrimKind::Box: {
      SurfacePoint s;
      bool outside = false;
      Vec3 q = x;
      for (int a = 0; a < 3; ++a) {
        Vec3 e(0, 0, 0);
        e[a] = 1;
        if (x[a] < p.p0[a]) q[a] = p.p0[a], outside = true, s.n[s.normals++] = -e;
        else if (x[a] > p.p1[a]) q[a] = p.p1[a], outside = true, s.n[s.normals++] = e;
      }
      if (outside) {
        // Faces through the closest point that x is not outside of (x level with them) are
        // adjacent too: a point beyond an edge, level with a face, is closest to that edge.
        const double tol = 1e-12 * (p.p1 - p.p0).norm();  // level up to rounding
        for (int a = 0; a < 3 && s.normals < 3; ++a) {
          Vec3 e(0, 0, 0);
          e[a] = 1;
          if (x[a] >= p.p0[a] && x[a] <= p.p1[a] && std::abs(x[a] - p.p0[a]) <= tol) s.n[s.normals++] = -e;
          else if (x[a] >= p.p0[a] && x[a] <= p.p1[a] && std::abs(x[a] - p.p1[a]) <= tol) s.n[s.normals++] = e;
        }
        s.p = q, s.sd = (x - q).norm();
        return s;
      }
      double m = kInf;
      for (int a = 0; a < 3; ++a) m = std::min({m, x[a] - p.p0[a], p.p1[a] - x[a]});
      s.sd = -m;
      bool moved = false;
      for (int a = 0; a < 3 && s.normals < 3; ++a) {
        Vec3 e(0, 0, 0);
        e[a] = 1;
        if (x[a] - p.p0[a] == m) {
          if (!moved) q[a] = p.p0[a], moved = true;
          s.n[s.normals++] = -e;
        } else if (p.p1[a] - x[a] == m) {
          if (!moved) q[a] = p.p1[a], moved = true;
          s.n[s.normals++] = e;
        }
      }
      s.p = q;
      return s;
    }
    case PrimKind::Cylinder: return cylinder_closest_point(p.p0, p.p1, p.r, x);
    case PrimKind::Capsule: {
      const Vec3 ab = p.p1 - p.p0;
      const double l2 = ab.sqrnorm();
      const double tt = l2 > 0 ? std::clamp(OpenMesh::dot(x - p.p0, ab) / l2, 0.0, 1.0) : 0.0;
      const Vec3 c = p.p0 + tt * ab;
      const Vec3 dv = x - c;
      const double l = dv.norm();
      const Vec3 n = l > 0 ? dv / l : (l2 > 0 ? perpendicular(ab / std::sqrt(l2)) : Vec3(0, 0, 1));
      return one(c + p.r * n, l - p.r, n);
    }
    case PrimKind::Torus: {
      const Vec3 xc = x - p.p0;
      const Vec3 inplane = xc - OpenMesh::dot(xc, p.w) * p.w;
      const double l = inplane.norm();
      const Vec3 dir = l > 0 ? inplane / l : p.u;
      const Vec3 q = p.p0 + p.r * dir;
      const Vec3 g = x - q;
      const double gl = g.norm();
      const Vec3 n = gl > 0 ? g / gl : p.w;
      return one(q + p.r2 * n, gl - p.r2, n);
    }
    case PrimKind::Sweep: {
      double tau = 0;
      sweep_signed_distance(p, x, &tau);
      const Vec3 shift = p.p0 + tau * (p.p1 - p.p0);
      SurfacePoint s = cylinder_closest(shift + Vec3(0, 0, p.z0), Vec3(0, 0, 1), p.z1 - p.z0, p.r, x);
      return s;
    }
    case PrimKind::Mesh: break;
  }
  return {};
}

}  // namespace meshprep::csg_detail
