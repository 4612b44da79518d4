// A flat-ended tool cylinder C = {|xy| <= r, z in [z0, z1]} (relative to the tool tip) swept
// along the tip segment p0 -> p1 (v = p1 - p0): K = {q : q - p0 - τ v ∈ C for some τ ∈ [0, 1]},
// a convex set. Along a line o + λ d, the inside set of K is the λ-projection of the planar
// convex region R = {(λ, τ) : w = o - p0 + λ d - τ v ∈ C, 0 <= τ <= 1}, bounded by the conic
// |w_xy| = r (an ellipse when d_xy and v_xy are independent, else two parallel lines) and the
// lines z0 = w_z, w_z = z1, τ = 0, τ = 1. A linear function's extremes over R lie at R's vertices
// (two boundary pieces meeting) or where the conic is tangent to λ = const, so the exact
// interval is the min / max λ over that finite candidate set (each in closed form), filtered by
// feasibility. d parallel to v (e.g. a line along the direction of travel): the interval is the
// capped cylinder's interval [α, β] stretched by the travel, [α + min(0,κ), β + max(0,κ)].
#include "pipeline/extract/csg/detail.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshprep::csg_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum Cid { T0, T1, ZLO, ZHI, S1, S2, QC };  // constraint ids; QC = the conic

// g(λ, τ) = a λ + b τ + c <= 0
struct Lin {
  double a, b, c;
  Cid id;
};

// Signed distance to the capped cylinder {|xy| <= r, z in [z0, z1]} (exact, 2D box in (ρ, z)).
double cylinder_sd(const Vec3& w, double r, double z0, double z1) {
  const double rho = std::sqrt(w[0] * w[0] + w[1] * w[1]);
  const double dr = rho - r, dz = std::max(z0 - w[2], w[2] - z1);
  if (dr <= 0 && dz <= 0) return std::max(dr, dz);
  const double pr = std::max(dr, 0.0), pz = std::max(dz, 0.0);
  return std::sqrt(pr * pr + pz * pz);
}

}  // namespace

void sweep_line(const Prim& s, const Vec3& o, const Vec3& d, std::vector<Ival>& out) {
  const Vec3 v = s.p1 - s.p0;
  const Vec3 e = o - s.p0;
  const double dd = d.sqrnorm(), vv = v.sqrnorm();
  if (!(dd > 0)) return;
  if (OpenMesh::cross(d, v).sqrnorm() <= 1e-24 * dd * vv) {
    std::vector<Ival> one;
    cylinder_line(s.p0 + Vec3(0, 0, s.z0), s.p0 + Vec3(0, 0, s.z1), s.r, o, d, one);
    if (one.empty()) return;
    const double kappa = vv > 0 ? OpenMesh::dot(v, d) / dd : 0.0;
    Ival iv = one[0];
    iv.in.t += std::min(0.0, kappa), iv.out.t += std::max(0.0, kappa);
    out.push_back(iv);
    return;
  }
  const double scale = std::max({s.r, s.z1 - s.z0, std::sqrt(vv), e.norm(), 1e-300});
  std::array<Lin, 6> lin;
  int nl = 0;
  lin[nl++] = {0, -1, 0, T0};
  lin[nl++] = {0, 1, -1, T1};
  if (d[2] != 0 || v[2] != 0) {
    lin[nl++] = {-d[2], v[2], s.z0 - e[2], ZLO};
    lin[nl++] = {d[2], -v[2], e[2] - s.z1, ZHI};
  } else if (e[2] < s.z0 || e[2] > s.z1) {
    return;
  }
  const double dxy2 = d[0] * d[0] + d[1] * d[1], vxy2 = v[0] * v[0] + v[1] * v[1];
  const double det = d[0] * (-v[1]) - d[1] * (-v[0]);
  const bool conic = det * det > 1e-24 * dxy2 * vxy2 && dxy2 > 0 && vxy2 > 0;
  if (!conic) {
    // d_xy and v_xy parallel: w_xy = e_xy + μ u with u the unit direction of the longer one and
    // μ = (d_xy.u) λ - (v_xy.u) τ (a length): |e_xy + μ u| <= r is a μ-range, two parallel
    // lines in (λ, τ) (or nothing / everything).
    if (vxy2 > 0 || dxy2 > 0) {
      const Vec3 u = vxy2 >= dxy2 ? Vec3(v[0], v[1], 0) / std::sqrt(vxy2) : Vec3(d[0], d[1], 0) / std::sqrt(dxy2);
      const double ka = d[0] * u[0] + d[1] * u[1], kb = -(v[0] * u[0] + v[1] * u[1]);
      const Vec3 exy(e[0], e[1], 0);
      const double mc = -OpenMesh::dot(exy, u);
      const Vec3 m = exy + mc * u;
      const double h2 = (s.r - m.norm()) * (s.r + m.norm());
      if (!(h2 > 0)) return;
      const double half = std::sqrt(h2);
      lin[nl++] = {-ka, -kb, mc - half, S1};  // μ >= mc - half
      lin[nl++] = {ka, kb, -(mc + half), S2};  // μ <= mc + half
    } else if (e[0] * e[0] + e[1] * e[1] >= s.r * s.r) {
      return;
    }
  }
  auto wpt = [&](double lam, double tau) { return e + lam * d - tau * v; };
  auto qval = [&](double lam, double tau) {
    const Vec3 w = wpt(lam, tau);
    return w[0] * w[0] + w[1] * w[1] - s.r * s.r;
  };
  const double tol_lin = 1e-11, tol_q = 1e-11 * s.r * scale;
  auto feasible = [&](double lam, double tau) {
    for (int i = 0; i < nl; ++i) {
      const double ta = lin[i].a * lam, tb = lin[i].b * tau;
      const double g = ta + tb + lin[i].c;
      const double gs = lin[i].id == T0 || lin[i].id == T1 ? 1.0 : scale;
      // Tolerance: the constraint's scale plus the rounding of its terms.
      if (g > tol_lin * gs + 1e-14 * (std::abs(ta) + std::abs(tb) + std::abs(lin[i].c))) return false;
    }
    return !conic || qval(lam, tau) <= tol_q;
  };
  double best_lo = kInf, best_hi = -kInf, lo_tau = 0, hi_tau = 0;
  auto consider = [&](double lam, double tau) {
    if (!std::isfinite(lam) || !std::isfinite(tau) || !feasible(lam, tau)) return;
    if (lam < best_lo) best_lo = lam, lo_tau = tau;
    if (lam > best_hi) best_hi = lam, hi_tau = tau;
  };
  // Vertices of two lines.
  for (int i = 0; i < nl; ++i)
    for (int j = i + 1; j < nl; ++j) {
      const double dt = lin[i].a * lin[j].b - lin[i].b * lin[j].a;
      if (std::abs(dt) <= 1e-14 * (std::abs(lin[i].a * lin[j].b) + std::abs(lin[i].b * lin[j].a))) continue;
      const double lam = (-lin[i].c * lin[j].b + lin[i].b * lin[j].c) / dt;
      const double tau = (-lin[i].a * lin[j].c + lin[i].c * lin[j].a) / dt;
      consider(lam, tau);
    }
  if (conic) {
    // A = [d_xy, -v_xy]: w_xy = e_xy + A (λ, τ).
    auto solve = [&](double tx, double ty, double& lam, double& tau) {  // A (λ, τ) = (tx, ty)
      lam = (tx * (-v[1]) - ty * (-v[0])) / det;
      tau = (d[0] * ty - d[1] * tx) / det;
    };
    // Tangent points to λ = const: w_xy ⊥ v_xy, |w_xy| = r.
    const double vl = std::sqrt(vxy2);
    for (int sg = -1; sg <= 1; sg += 2) {
      const double tx = sg * s.r * (-v[1]) / vl - e[0], ty = sg * s.r * v[0] / vl - e[1];
      double lam, tau;
      solve(tx, ty, lam, tau);
      consider(lam, tau);
    }
    // Each line against the conic: point P + σ D on a λ + b τ + c = 0.
    for (int i = 0; i < nl; ++i) {
      const Lin& L = lin[i];
      double pl, pt, dl, dtau;
      if (std::abs(L.a) >= std::abs(L.b)) pl = -L.c / L.a, pt = 0, dl = -L.b / L.a, dtau = 1;
      else pl = 0, pt = -L.c / L.b, dl = 1, dtau = -L.a / L.b;
      const Vec3 w0 = wpt(pl, pt), dw = dl * d - dtau * v;
      const Vec3 w0xy(w0[0], w0[1], 0), dwxy(dw[0], dw[1], 0);
      const double aa = dwxy.sqrnorm();
      if (!(aa > 0)) continue;
      const double sc = -OpenMesh::dot(w0xy, dwxy) / aa;
      const Vec3 m = w0xy + sc * dwxy;
      const double h2 = (s.r - m.norm()) * (s.r + m.norm());
      if (h2 < 0) continue;
      const double half = std::sqrt(h2 / aa);
      for (double sig : {sc - half, sc + half}) consider(pl + sig * dl, pt + sig * dtau);
    }
  }
  if (!(best_lo < best_hi)) return;
  // Normals from the constraints active at the extreme points.
  auto normal_at = [&](double lam, double tau, bool entering) {
    const Vec3 w = wpt(lam, tau);
    const double rho = std::sqrt(w[0] * w[0] + w[1] * w[1]);
    const Vec3 nr = rho > 0 ? Vec3(w[0] / rho, w[1] / rho, 0) : Vec3(0, 0, 0);
    const double ta = 1e-9;
    const bool at0 = std::abs(tau) <= ta, at1 = std::abs(tau - 1) <= ta;
    const bool side = std::abs(rho - s.r) <= ta * scale && rho > 0;
    const bool bot = std::abs(w[2] - s.z0) <= ta * scale, top = std::abs(w[2] - s.z1) <= ta * scale;
    Vec3 cand[4];
    int nc = 0;
    if (side) cand[nc++] = nr;
    if (bot) cand[nc++] = Vec3(0, 0, -1);
    if (top) cand[nc++] = Vec3(0, 0, 1);
    if (side && (bot || top)) {
      const Vec3 nz(0, 0, bot ? -1 : 1);
      const double a = OpenMesh::dot(nr, v), b = OpenMesh::dot(nz, v);
      if (a * b <= 0 && (a != 0 || b != 0)) {
        const Vec3 n = std::abs(b) * nr + std::abs(a) * nz;
        cand[nc++] = n / n.norm();
      }
    }
    if (nc == 0) return nr.sqrnorm() > 0 ? nr : Vec3(0, 0, entering ? -1.0 : 1.0);
    const double vn = std::sqrt(vv), tv = 1e-7 * vn;
    Vec3 best(0, 0, 0);
    double best_key = kInf;
    for (int pass = 0; pass < 2 && best_key == kInf; ++pass)
      for (int i = 0; i < nc; ++i) {
        const double nv = OpenMesh::dot(cand[i], v);
        const bool valid = at0 ? nv <= tv : at1 ? nv >= -tv : std::abs(nv) <= tv;
        if (pass == 0 && !valid) continue;
        const double key = entering ? OpenMesh::dot(cand[i], d) : -OpenMesh::dot(cand[i], d);
        if (key < best_key) best_key = key, best = cand[i];
      }
    return best;
  };
  out.push_back({{best_lo, normal_at(best_lo, lo_tau, true), -1}, {best_hi, normal_at(best_hi, hi_tau, false), -1}});
}

double sweep_signed_distance(const Prim& s, const Vec3& x, double* tau_out) {
  // sd(x - p0 - τ v, C) is convex in τ (signed distance to a convex set, affine argument):
  // golden-section search to the last bit. Exact outside K (distance to a union of the tool
  // positions); inside it is the largest depth within one tool position, which equals the depth
  // in K for points closer to the surface than the tool radius and the distance to its ends.
  const Vec3 v = s.p1 - s.p0;
  auto f = [&](double t) { return cylinder_sd(x - s.p0 - t * v, s.r, s.z0, s.z1); };
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double a = 0, b = 1;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 90 && b - a > 1e-13; ++it) {
    if (fc <= fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
    else a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
  }
  double tau = 0.5 * (a + b), best = f(tau);
  for (double t : {0.0, 1.0})
    if (const double ft = f(t); ft < best) best = ft, tau = t;
  // The minimum may be flat (a point on the floor or top of the swept tool is on the surface of
  // a whole range of tool positions): take the middle of the range, where the point is deepest
  // inside the tool's other faces, so the closest face (and its normal) is the swept one.
  const double tol = 1e-12 * std::max({s.r, s.z1 - s.z0, v.norm()});
  auto edge = [&](double inside, double outside) {  // f(inside) <= best + tol < f(outside)
    if (f(outside) <= best + tol) return outside;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (inside + outside);
      (f(m) <= best + tol ? inside : outside) = m;
    }
    return inside;
  };
  const bool flat_lo = tau > 1e-9 && f(std::max(0.0, tau - 1e-9)) <= best + tol;
  const bool flat_hi = tau < 1 - 1e-9 && f(std::min(1.0, tau + 1e-9)) <= best + tol;
  if (flat_lo || flat_hi) {
    const double lo = flat_lo ? edge(tau, 0.0) : tau, hi = flat_hi ? edge(tau, 1.0) : tau;
    if (hi - lo > 1e-9) tau = 0.5 * (lo + hi), best = std::min(best, f(tau));
  }
  if (tau_out) *tau_out = tau;
  return best;
}

bool sweep_contains(const Prim& s, const Vec3& x) {
  // τ-interval of each constraint, intersected: z, then the quadratic in xy.
  const Vec3 v = s.p1 - s.p0, e = x - s.p0;
  double lo = 0, hi = 1;
  if (v[2] != 0) {
    const double ta = (e[2] - s.z1) / v[2], tb = (e[2] - s.z0) / v[2];
    lo = std::max(lo, std::min(ta, tb)), hi = std::min(hi, std::max(ta, tb));
  } else if (e[2] < s.z0 || e[2] > s.z1) {
    return false;
  }
  if (lo > hi) return false;
  const double vxy2 = v[0] * v[0] + v[1] * v[1];
  const double exy2 = e[0] * e[0] + e[1] * e[1];
  if (vxy2 > 0) {
    const double tc = (e[0] * v[0] + e[1] * v[1]) / vxy2;
    const double mx = e[0] - tc * v[0], my = e[1] - tc * v[1];
    const double h2 = s.r * s.r - (mx * mx + my * my);
    if (h2 < 0) return false;
    const double half = std::sqrt(h2 / vxy2);
    lo = std::max(lo, tc - half), hi = std::min(hi, tc + half);
    return lo <= hi;
  }
  return exy2 <= s.r * s.r;
}

}  // namespace meshprep::csg_detail
