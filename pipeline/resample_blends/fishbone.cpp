// The fishbone of one blend (fishbone.h): the blend's boundary arranged into rims and ends, the
// rib spacing and profile segments, then the grid and its zig-zag stitches.
#include "pipeline/resample_blends/fishbone.h"

#include "pipeline/core/polygon.h"
#include "pipeline/resample_blends/fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace meshprep::blends {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
// Ears of a chain (dejog) have no angle under this: a straight run is no jog.
constexpr double kMinStitchAngle = std::numbers::pi / 180;

double mean_param(const Spine& spine, const std::vector<int>& chain, const std::vector<Vec3>& pos) {
  double s = 0;
  for (int v : chain) s += spine.param(pos[static_cast<std::size_t>(v)]);
  return chain.empty() ? 0 : s / static_cast<double>(chain.size());
}

// Whether a loop's edges run along the spine's tangent (summed), to orient closed rims.
bool runs_forward(const Spine& spine, const std::vector<int>& loop, const std::vector<Vec3>& pos) {
  double sum = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec3& p = pos[static_cast<std::size_t>(loop[i])];
    const Vec3& q = pos[static_cast<std::size_t>(loop[(i + 1) % loop.size()])];
    Vec3 c, t;
    double r;
    spine.at(spine.param(0.5 * (p + q)), c, t, r);
    sum += OpenMesh::dot(q - p, t);
  }
  return sum >= 0;
}

// The cyclic run of `loop` from index i to index j inclusive.
std::vector<int> cyclic_run(const std::vector<int>& loop, std::size_t i, std::size_t j) {
  std::vector<int> out;
  for (std::size_t k = i;; k = (k + 1) % loop.size()) {
    out.push_back(loop[k]);
    if (k == j || out.size() > loop.size()) break;
  }
  return out;
}

// The point where the plane (c, t) crosses the polyline (a loop when `closed`) nearest to c.
bool cross_plane(const std::vector<int>& chain, bool closed, const std::vector<Vec3>& pos, const Vec3& c, const Vec3& t,
                 Vec3& out, std::size_t* segment = nullptr) {
  double best = INFINITY;
  const std::size_t n = chain.size();
  if (n == 0) return false;
  const std::size_t segs = closed ? n : n - 1;
  if (n == 1) {
    out = pos[static_cast<std::size_t>(chain[0])];
    return true;
  }
  for (std::size_t i = 0; i < segs; ++i) {
    const Vec3& p = pos[static_cast<std::size_t>(chain[i])];
    const Vec3& q = pos[static_cast<std::size_t>(chain[(i + 1) % n])];
    const double dp = OpenMesh::dot(p - c, t), dq = OpenMesh::dot(q - c, t);
    if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || dp == dq) continue;
    const Vec3 x = p + (q - p) * (dp / (dp - dq));
    const double d = (x - c).sqrnorm();
    if (d < best) {
      best = d;
      out = x;
      if (segment) *segment = i;
    }
  }
  return best < INFINITY;
}

// Rotation of v (orthogonal to unit axis t) about t by angle a.
Vec3 rotate(const Vec3& v, const Vec3& t, double a) { return std::cos(a) * v + std::sin(a) * OpenMesh::cross(t, v); }

// One rib's open profile: the arc from the rim-0 crossing to the rim-1 crossing about the centre.
struct Arc {
  Vec3 centre, tangent, e0;  // e0: unit direction to the rim-0 crossing
  double r0 = 0, r1 = 0;     // distances of the two crossings
  double angle = 0;          // signed, about tangent
  double radius = 0;         // fitted signed radius
  Vec3 n0{0, 0, 0}, n1{0, 0, 0};  // outward normals of the neighbours' faces at the crossings (if known)
};

bool rib_arc(const Spine& spine, const BlendFrame& f, const std::vector<Vec3>& pos, double s, bool long_arc, Arc& a) {
  spine.at(s, a.centre, a.tangent, a.radius);
  const bool closed = f.kind == BlendFrame::Kind::ClosedFillet;
  Vec3 p0, p1;
  std::size_t k0 = 0, k1 = 0;
  if (!cross_plane(f.rim0, closed, pos, a.centre, a.tangent, p0, &k0) || !cross_plane(f.rim1, closed, pos, a.centre, a.tangent, p1, &k1))
    return false;
  if (k0 < f.rim_normal0.size() && k1 < f.rim_normal1.size()) {
    a.n0 = f.rim_normal0[k0];
    a.n1 = f.rim_normal1[k1];
  }
  Vec3 u0 = p0 - a.centre, u1 = p1 - a.centre;
  u0 -= OpenMesh::dot(u0, a.tangent) * a.tangent;
  u1 -= OpenMesh::dot(u1, a.tangent) * a.tangent;
  a.r0 = u0.norm();
  a.r1 = u1.norm();
  const double r = std::abs(a.radius);
  // The rims must lie on the fitted circle (a loose bound: rims are where the fit is weakest).
  const double reach = f.rim_reach * r;
  if (!(a.r0 > 0.5 * r && a.r0 < reach && a.r1 > 0.5 * r && a.r1 < reach)) return false;
  a.e0 = u0 / a.r0;
  a.angle = std::atan2(OpenMesh::dot(OpenMesh::cross(u0, u1), a.tangent), OpenMesh::dot(u0, u1));
  if (long_arc) a.angle = a.angle > 0 ? a.angle - kTwoPi : a.angle + kTwoPi;
  return std::abs(a.angle) > 1e-6;
}

RibGeometry rib_geometry(const Arc& a) {
  RibGeometry g;
  g.centre = a.centre;
  g.tangent = a.tangent;
  g.e0 = a.e0;
  g.e1 = rotate(a.e0, a.tangent, a.angle);
  g.r0 = a.r0;
  g.r1 = a.r1;
  g.angle = a.angle;
  g.sign = a.radius >= 0 ? 1 : -1;
  g.n0 = a.n0;
  g.n1 = a.n1;
  return g;
}

bool is_open_profile(BlendFrame::Kind k) { return k == BlendFrame::Kind::Fillet || k == BlendFrame::Kind::ClosedFillet; }
bool is_closed_spine(BlendFrame::Kind k) { return k == BlendFrame::Kind::ClosedFillet || k == BlendFrame::Kind::Torus; }

// The spine interval the fishbone covers: between the ends, or all of a loop.
bool spine_range(const Spine& spine, const BlendFrame& f, const std::vector<Vec3>& pos, double& s0, double& s1) {
  if (is_closed_spine(f.kind)) {
    s0 = 0;
    s1 = spine.length();
  } else {
    // The innermost point of each end: a jagged end (the strip grown a ring into a vertex blend)
    // stays beyond the first and last ribs.
    s0 = -INFINITY;
    s1 = INFINITY;
    for (int v : f.end0) s0 = std::max(s0, spine.param(pos[static_cast<std::size_t>(v)]));
    for (int v : f.end1) s1 = std::min(s1, spine.param(pos[static_cast<std::size_t>(v)]));
    // Ribs only where both rims run (a slanted or tapered end: one rim stops short of the other);
    // the end stitches cover the rest.
    for (const auto* rim : {&f.rim0, &f.rim1}) {
      if (rim->empty()) continue;
      double lo = INFINITY, hi = -INFINITY;
      for (int v : *rim) {
        const double t = spine.param(pos[static_cast<std::size_t>(v)]);
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      s0 = std::max(s0, lo);
      s1 = std::min(s1, hi);
    }
  }
  return s1 - s0 > 0;
}

bool wants_long_arc(const Blend& b) {
  std::size_t n = 0;
  for (const BlendProfile& p : b.spine) n += p.opening_angle > std::numbers::pi && p.opening_angle < kTwoPi;
  return 2 * n > b.spine.size();
}

class Stitcher {
 public:
  // The expected normal of a triangle is the fitted surface's (the nearest rib's circle, carried
  // on past the spine's ends) at its centroid: the input's vertex normals are skewed on rims and
  // feature lines (a cap circle's vertices average the cap and the side).
  Stitcher(BlendPatch& p, const std::vector<Vec3>& pos, const std::vector<Vec3>& normals, const Spine& spine)
      : p_(p), pos_(pos), normals_(normals), spine_(spine) {}

  const Vec3& point(int id) const { return id >= 0 ? pos_[static_cast<std::size_t>(id)] : p_.points[static_cast<std::size_t>(-1 - id)]; }
  const Vec3& normal(int id) const {
    return id >= 0 ? normals_[static_cast<std::size_t>(id)] : p_.normals[static_cast<std::size_t>(-1 - id)];
  }

  // Triangulates between chains P and Q (the polygon P forward, Q backward), shorter diagonal
  // first, unless its triangle turns from the surface where the other does not (a jagged end or
  // rim). Where both turn by more than 60°, an ear of three consecutive input vertices of one
  // chain is cut off instead when it agrees (a jagged end stepping along the spine). Agreement is
  // judged in the orientation the shortest-diagonal strip has in the majority (orient_from turns
  // the unit afterwards).
  void zigzag(std::vector<int> P, std::vector<int> Q) {
    const std::size_t first = p_.tris.size();
    strip(P, Q, 0);
    double sum = 0;
    for (std::size_t k = first; k < p_.tris.size(); ++k) sum += agreement(p_.tris[k]);
    p_.tris.resize(first);
    strip(P, Q, sum >= 0 ? 1 : -1);
  }

  // The strip itself; sign 0: shortest diagonals only.
  void strip(std::vector<int> P, std::vector<int> Q, int sign) {
    std::size_t i = 0, j = 0;
    bool cut = false;  // an ear was cut at this step: no fan of ears from one vertex
    while (i + 1 < P.size() || j + 1 < Q.size()) {
      bool advance_p;
      if (i + 1 == P.size()) advance_p = false;
      else if (j + 1 == Q.size()) advance_p = true;
      else {
        const double fp = sign * agreement({P[i], P[i + 1], Q[j]}), fq = sign * agreement({P[i], Q[j + 1], Q[j]});
        if (sign != 0 && !cut && std::max(fp, fq) < 0.5 && cut_ear(P, Q, i, j, sign)) {
          cut = true;
          continue;
        }
        cut = false;
        if (sign != 0 && std::min(fp, fq) < 0.9 && std::abs(fp - fq) > 0.05) advance_p = fp > fq;
        else advance_p = (point(P[i + 1]) - point(Q[j])).sqrnorm() <= (point(P[i]) - point(Q[j + 1])).sqrnorm();
      }
      if (advance_p) p_.tris.push_back({P[i], P[i + 1], Q[j]}), ++i;
      else p_.tris.push_back({P[i], Q[j + 1], Q[j]}), ++j;
    }
  }

  // The better agreeing ear (P_i, P_i+1, P_i+2) or (Q_j+2, Q_j+1, Q_j) of input vertices, when it
  // agrees (cosine >= 0.7): emitted, its middle vertex dropped from its chain.
  bool cut_ear(std::vector<int>& P, std::vector<int>& Q, std::size_t i, std::size_t j, int sign) {
    auto old = [](int a, int b, int c) { return a >= 0 && b >= 0 && c >= 0; };
    const double ep = i + 2 < P.size() && old(P[i], P[i + 1], P[i + 2]) ? sign * agreement({P[i], P[i + 1], P[i + 2]}) : -2;
    const double eq = j + 2 < Q.size() && old(Q[j], Q[j + 1], Q[j + 2]) ? sign * agreement({Q[j + 2], Q[j + 1], Q[j]}) : -2;
    if (std::max(ep, eq) < 0.7) return false;
    if (ep >= eq) {
      p_.tris.push_back({P[i], P[i + 1], P[i + 2]});
      P.erase(P.begin() + static_cast<std::ptrdiff_t>(i + 1));
    } else {
      p_.tris.push_back({Q[j + 2], Q[j + 1], Q[j]});
      Q.erase(Q.begin() + static_cast<std::ptrdiff_t>(j + 1));
    }
    return true;
  }

  // Triangulates between chains P and Q by their parameters along the strip (made
  // non-decreasing; `scale` turns a parameter step into a length): the chain whose next vertex
  // comes first advances, ties by the shorter diagonal. Jogs of an input chain (steps mostly
  // across the strip, where a jagged end or rim steps) are cut off as ears first.
  void merge(std::vector<int> P, std::vector<int> Q, std::vector<double> tp, std::vector<double> tq, double scale) {
    int sign = 0;
    if (scale > 0) {  // the orientation the plain merge has in the majority decides the ears
      const std::size_t first = p_.tris.size();
      merge_chains(P, Q, tp, tq);
      double sum = 0;
      for (std::size_t k = first; k < p_.tris.size(); ++k) sum += agreement(p_.tris[k]);
      p_.tris.resize(first);
      sign = sum >= 0 ? 1 : -1;
    }
    dejog(P, tp, scale, true, sign);
    dejog(Q, tq, scale, false, sign);
    merge_chains(P, Q, std::move(tp), std::move(tq));
  }

  void merge_chains(const std::vector<int>& P, const std::vector<int>& Q, std::vector<double> tp, std::vector<double> tq) {
    for (std::size_t k = 1; k < tp.size(); ++k) tp[k] = std::max(tp[k], tp[k - 1]);
    for (std::size_t k = 1; k < tq.size(); ++k) tq[k] = std::max(tq[k], tq[k - 1]);
    std::size_t i = 0, j = 0;
    while (i + 1 < P.size() || j + 1 < Q.size()) {
      bool advance_p;
      if (i + 1 == P.size()) advance_p = false;
      else if (j + 1 == Q.size()) advance_p = true;
      else if (tp[i + 1] != tq[j + 1]) advance_p = tp[i + 1] < tq[j + 1];
      else advance_p = (point(P[i + 1]) - point(Q[j])).sqrnorm() <= (point(P[i]) - point(Q[j + 1])).sqrnorm();
      if (advance_p) p_.tris.push_back({P[i], P[i + 1], Q[j]}), ++i;
      else p_.tris.push_back({P[i], Q[j + 1], Q[j]}), ++j;
    }
  }

  // Cuts ears off a chain of input vertices (forward: the polygon runs along it) at each step whose
  // parameter advance (x scale) is under half its length, never at the chain's ends: of the two
  // ears at the jog (dropping either of its vertices), the one that agrees with the strip's
  // orientation (sign), i.e. the jog's convex corner.
  void dejog(std::vector<int>& C, std::vector<double>& t, double scale, bool forward, int sign) {
    if (!(scale > 0) || sign == 0) return;
    auto ear_at = [&](std::size_t mid) {
      return forward ? std::array<int, 3>{C[mid - 1], C[mid], C[mid + 1]} : std::array<int, 3>{C[mid + 1], C[mid], C[mid - 1]};
    };
    auto usable = [&](std::size_t mid) {
      return mid >= 1 && mid + 1 < C.size() && C[mid - 1] >= 0 && C[mid] >= 0 && C[mid + 1] >= 0 &&
             min_angle(ear_at(mid)) >= kMinStitchAngle;
    };
    for (std::size_t k = 0; k + 1 < C.size() && C.size() > 2;) {
      const double len = (point(C[k + 1]) - point(C[k])).norm();
      if (C[k] < 0 || C[k + 1] < 0 || std::abs(t[k + 1] - t[k]) * scale >= 0.5 * len) {
        ++k;
        continue;
      }
      const double fa = usable(k) ? sign * agreement(ear_at(k)) : -2;
      const double fb = usable(k + 1) ? sign * agreement(ear_at(k + 1)) : -2;
      if (std::max(fa, fb) < 0) {  // a straight run, or no convex corner: no jog to cut
        ++k;
        continue;
      }
      const std::size_t mid = fa >= fb ? k : k + 1;
      p_.tris.push_back(ear_at(mid));
      C.erase(C.begin() + static_cast<std::ptrdiff_t>(mid));
      t.erase(t.begin() + static_cast<std::ptrdiff_t>(mid));
      k = mid > 1 ? mid - 2 : 0;
    }
  }

  // The polygon P forward then Q backward, ear-clipped (a planar stitch, however jagged its
  // chains); the zigzag when it cannot be.
  void clip(const std::vector<int>& P, const std::vector<int>& Q) {
    std::vector<int> ids(P);
    ids.insert(ids.end(), Q.rbegin(), Q.rend());
    std::vector<Vec3> pts;
    for (int id : ids) pts.push_back(point(id));
    std::vector<std::array<std::size_t, 3>> ears;
    if (!ear_clip(pts, ears, true)) {
      zigzag(P, Q);
      return;
    }
    for (const auto& t : ears) p_.tris.push_back({ids[t[0]], ids[t[1]], ids[t[2]]});
  }

  // The same between two loops: Q starts at the vertex nearest P's first, both run the same way.
  void zigzag_loops(std::vector<int> P, std::vector<int> Q) {
    align_loops(P, Q);
    zigzag(P, Q);
  }

  // Q rotated to start at the vertex nearest P's first and turned to run the same way; both
  // closed by repeating their first vertex.
  void align_loops(std::vector<int>& P, std::vector<int>& Q) const {
    std::size_t best = 0;
    double d = INFINITY;
    for (std::size_t k = 0; k < Q.size(); ++k) {
      const double dk = (point(Q[k]) - point(P[0])).sqrnorm();
      if (dk < d) d = dk, best = k;
    }
    std::rotate(Q.begin(), Q.begin() + static_cast<std::ptrdiff_t>(best), Q.end());
    if (OpenMesh::dot(turning(P), turning(Q)) < 0) std::reverse(Q.begin() + 1, Q.end());
    P.push_back(P[0]);
    Q.push_back(Q[0]);
  }

  // The same between two loops aligned as zigzag_loops aligns them, by arc length, or (by_spine:
  // rims along a closed spine) by the spine position, unwrapped around the loop, which also cuts
  // a rim's jogs off (dejog).
  void merge_loops(std::vector<int> P, std::vector<int> Q, bool by_spine) {
    align_loops(P, Q);
    const double L = spine_.length();
    auto params = [&](const std::vector<int>& C) {
      std::vector<double> t(C.size(), 0);
      if (by_spine && spine_.closed() && L > 0) {
        double prev = spine_.param(point(C[0])), acc = 0;
        for (std::size_t k = 1; k < C.size(); ++k) {
          const double here = spine_.param(point(C[k]));
          double d = here - prev;
          if (d > 0.5 * L) d -= L;
          if (d < -0.5 * L) d += L;
          acc += d;
          t[k] = acc;
          prev = here;
        }
        for (double& x : t) x = t.back() != 0 ? x / t.back() : 0;
      } else {
        for (std::size_t k = 1; k < C.size(); ++k) t[k] = t[k - 1] + (point(C[k]) - point(C[k - 1])).norm();
        for (double& x : t) x /= t.back() > 0 ? t.back() : 1;
      }
      return t;
    };
    merge(P, Q, params(P), params(Q), by_spine && spine_.closed() ? L : 0);
  }

  // Turns the triangles from `first` on to agree (in the majority) with the expected normals.
  void orient_from(std::size_t first) {
    double agree = 0;
    for (std::size_t k = first; k < p_.tris.size(); ++k) agree += OpenMesh::dot(face_normal(p_.tris[k]), expected(p_.tris[k]));
    if (agree < 0)
      for (std::size_t k = first; k < p_.tris.size(); ++k) std::swap(p_.tris[k][1], p_.tris[k][2]);
  }

  // Builds one stitch by the first of `ways` whose triangles, once oriented, all agree with the
  // expected normals to min_cos; when none does, the last way's triangles stay (check() reports).
  template <class... Way>
  void first_that_holds(double min_cos, Way&&... ways) {
    const std::size_t start = p_.tris.size();
    bool held = false;
    auto attempt = [&](auto& way) {
      if (held) return;
      p_.tris.resize(start);
      way();
      orient_from(start);
      held = true;
      for (std::size_t k = start; k < p_.tris.size() && held; ++k) held = agreement(p_.tris[k]) >= min_cos;
    };
    (attempt(ways), ...);
  }

  // Whether a stitch triangle is as fair as the grid: every angle >= min_angle (rad) and its
  // normal within acos(min_cos) of the fitted surface's.
  bool fair(std::size_t k, double min_angle_rad, double min_cos) const {
    return min_angle(p_.tris[k]) >= min_angle_rad && agreement(p_.tris[k]) >= min_cos;
  }

  double min_angle(const std::array<int, 3>& t) const {
    // The smallest angle is opposite the shortest edge (law of sines): one atan2.
    const Vec3 &a = point(t[0]), &b = point(t[1]), &c = point(t[2]);
    const double ab = (b - a).sqrnorm(), bc = (c - b).sqrnorm(), ca = (a - c).sqrnorm();
    const Vec3 &apex = bc <= ab && bc <= ca ? a : ca <= ab ? b : c;
    const Vec3 &u = &apex == &a ? b : &apex == &b ? c : a, &v = &apex == &a ? c : &apex == &b ? a : b;
    return std::atan2(OpenMesh::cross(u - apex, v - apex).norm(), OpenMesh::dot(u - apex, v - apex));
  }

  // Why a triangle is unusable (and which: `bad`), or empty. Call after strip_tris is set.
  std::string check(std::size_t& bad) const {
    for (std::size_t k = 0; k < p_.tris.size(); ++k) {
      const auto& t = p_.tris[k];
      bad = k;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return "a stitch triangle repeats a vertex";
      const Vec3 n = face_normal(t);
      if (!(n.norm() > 0)) return "a degenerate triangle";
      // Stitches are remeshed with the surroundings: only no fold there.
      if (OpenMesh::dot(n.normalized(), expected(t)) < (k < p_.strip_tris ? 0.5 : 0.0)) {
        return k < p_.strip_tris ? "a grid triangle turned more than 60 degrees from the fitted surface"
                                 : "a stitch folds (a triangle turned more than 90 degrees from the fitted surface)";
      }
    }
    return {};
  }

 private:
  // Cosine between a triangle's normal and the expected one (-1 when degenerate).
  double agreement(const std::array<int, 3>& t) const {
    const Vec3 n = face_normal(t);
    return n.norm() > 0 ? OpenMesh::dot(n.normalized(), expected(t)) : -1;
  }
  Vec3 face_normal(const std::array<int, 3>& t) const {
    return OpenMesh::cross(point(t[1]) - point(t[0]), point(t[2]) - point(t[0]));
  }
  Vec3 expected(const std::array<int, 3>& t) const {
    if (t[0] < 0 && t[1] < 0 && t[2] < 0) {  // grid samples carry the fitted normal exactly
      const Vec3 n = normal(t[0]) + normal(t[1]) + normal(t[2]);
      if (n.norm() > 0) return n.normalized();
    }
    const Vec3 q = (point(t[0]) + point(t[1]) + point(t[2])) / 3.0;
    Vec3 c, tan;
    double r;
    spine_.at(spine_.param(q), c, tan, r);
    Vec3 d = q - c;
    d -= OpenMesh::dot(d, tan) * tan;
    if (d.norm() > 0) return (r >= 0 ? 1.0 : -1.0) * d.normalized();
    const Vec3 n = normal(t[0]) + normal(t[1]) + normal(t[2]);  // on the spine itself: the vertices'
    return n.norm() > 0 ? n.normalized() : n;
  }
  Vec3 turning(const std::vector<int>& loop) const {
    Vec3 c(0, 0, 0), n(0, 0, 0);
    for (int v : loop) c += point(v);
    c /= static_cast<double>(loop.size());
    for (std::size_t k = 0; k < loop.size(); ++k) n += OpenMesh::cross(point(loop[k]) - c, point(loop[(k + 1) % loop.size()]) - c);
    return n;
  }

  BlendPatch& p_;
  const std::vector<Vec3>& pos_;
  const std::vector<Vec3>& normals_;
  const Spine& spine_;
};

}  // namespace

const char* kind_name(BlendFrame::Kind k) {
  switch (k) {
    case BlendFrame::Kind::Fillet: return "fillet";
    case BlendFrame::Kind::ClosedFillet: return "closed_fillet";
    case BlendFrame::Kind::Cylinder: return "cylinder";
    case BlendFrame::Kind::Torus: return "torus";
  }
  return "fillet";
}

BlendFrame frame_blend(const Blend& b, const Spine& spine, const std::vector<Vec3>& pos) {
  BlendFrame f;
  using K = BlendFrame::Kind;
  f.kind = b.closed_spine ? (b.closed_profile ? K::Torus : K::ClosedFillet) : (b.closed_profile ? K::Cylinder : K::Fillet);
  if (b.spine.empty()) {
    f.failure = "no spine";
    return f;
  }
  for (const auto& loop : b.boundary_loops) {
    std::vector<int> sorted = loop;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      f.failure = "its boundary touches itself";
      return f;
    }
  }
  const std::size_t loops = b.boundary_loops.size();
  switch (f.kind) {
    case K::Torus:
      if (loops != 0) f.failure = "a closed profile on a closed spine with a boundary";
      break;
    case K::Cylinder:
      if (loops != 2) {
        f.failure = "a closed profile with " + std::to_string(loops) + " boundary loops (not 2 ends)";
        break;
      }
      f.end0 = b.boundary_loops[0];
      f.end1 = b.boundary_loops[1];
      if (mean_param(spine, f.end0, pos) > mean_param(spine, f.end1, pos)) std::swap(f.end0, f.end1);
      break;
    case K::ClosedFillet:
      if (loops != 2 || b.rims.size() != 2 || b.end_edges != 0) {
        f.failure = "a closed spine whose boundary is not two rim loops";
        break;
      }
      f.rim0 = b.boundary_loops[0];
      f.rim1 = b.boundary_loops[1];
      if (!runs_forward(spine, f.rim0, pos)) std::reverse(f.rim0.begin(), f.rim0.end());
      if (!runs_forward(spine, f.rim1, pos)) std::reverse(f.rim1.begin(), f.rim1.end());
      break;
    case K::Fillet: {
      // The loop's two paths between its vertices farthest down and up the spine are the rims
      // with the ends as single vertices; trim_rim_jogs then hands each rim's jagged ends over
      // to the ends (the run direction of the boundary edges is unreliable there).
      if (loops != 1) {
        f.failure = std::to_string(loops) + " boundary loops (a fillet has 1)";
        break;
      }
      const auto& loop = b.boundary_loops[0];
      std::size_t lo = 0, hi = 0;
      double s_lo = INFINITY, s_hi = -INFINITY;
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const double si = spine.param(pos[static_cast<std::size_t>(loop[i])]);
        if (si < s_lo) s_lo = si, lo = i;
        if (si > s_hi) s_hi = si, hi = i;
      }
      if (lo == hi) {
        f.failure = "its boundary does not run along the spine";
        break;
      }
      f.rim0 = cyclic_run(loop, lo, hi);
      f.rim1 = cyclic_run(loop, hi, lo);
      std::reverse(f.rim1.begin(), f.rim1.end());
      f.end0 = {loop[lo]};
      f.end1 = {loop[hi]};
      break;
    }
  }
  return f;
}

namespace {

// Rib spacing from the largest profile step w: at most aspect × w, and limited by the spine's
// turning; the ribs fill [s0, s1].
void set_spacing(const Spine& spine, const BlendFrame& frame, const FishboneParams& params, double s0, double s1, double w,
                 BlendPatch& out) {
  double h = params.max_aspect * w;
  const double k = spine.max_curvature(params.size);
  if (k > 0) h = std::min(h, std::max(params.max_jump_rad / k, w / params.max_aspect));
  const double len = s1 - s0;
  const std::size_t m = std::max<std::size_t>(is_closed_spine(frame.kind) ? 3 : 2, static_cast<std::size_t>(std::ceil(len / h - 1e-9)));
  out.spacing = len / static_cast<double>(m);
  out.ribs = is_closed_spine(frame.kind) ? m : m - 1;
}

// The plan of a new profile: every part's segments from its longest run over the sampled ribs
// (straight runs at w_target, the arc also at the largest normal jump), the same on every rib.
void plan_replacement(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                      const FishboneParams& params, double s0, double s1, double w_target, BlendPatch& out) {
  if (!is_open_profile(frame.kind)) {
    out.failure = "a closed profile has no neighbouring surfaces to give a new profile between";
    return;
  }
  const bool long_arc = wants_long_arc(b);
  double len[3] = {0, 0, 0}, arc = 0;
  constexpr int kSamples = 16;
  for (int i = 0; i <= kSamples; ++i) {
    Arc a;
    if (!rib_arc(spine, frame, pos, s0 + (s1 - s0) * (0.5 + i) / (kSamples + 1), long_arc, a)) {
      out.failure = "a rib does not reach both rims on the fitted circle";
      return;
    }
    NewProfile np;
    if (!np.set(rib_geometry(a), params.target, out.failure)) return;
    for (int k = 0; k < 3; ++k) len[k] = std::max(len[k], np.length(k));
    arc = std::max(arc, np.arc_angle());
  }
  auto pieces = [&](double l, std::size_t at_least) {
    return std::max(at_least, static_cast<std::size_t>(std::ceil(l / w_target - 1e-9)));
  };
  ProfileCounts& c = out.counts;
  switch (params.target.mode) {
    case ProfileMode::Sharp:
      c.part[0] = pieces(len[0], 1);
      c.part[2] = pieces(len[2], 1);
      break;
    case ProfileMode::Chamfer: c.part[0] = pieces(len[0], 2); break;
    default:  // Radius: straight runs shorter than a quarter step are left out
      c.part[0] = len[0] < 0.25 * w_target ? 0 : pieces(len[0], 1);
      c.part[2] = len[2] < 0.25 * w_target ? 0 : pieces(len[2], 1);
      c.part[1] = std::max(pieces(len[1], 1), static_cast<std::size_t>(std::ceil(arc / params.max_jump_rad - 1e-9)));
      if (c.total() < 2) c.part[1] = 2;
      break;
  }
  double w = 0;
  for (int k = 0; k < 3; ++k)
    if (c.part[k] > 0) w = std::max(w, len[k] / static_cast<double>(c.part[k]));
  out.target = params.target;
  out.segments = c.total();
  set_spacing(spine, frame, params, s0, s1, w, out);
}

}  // namespace

void plan_fishbone(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                   const FishboneParams& params, BlendPatch& out) {
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, frame, pos, s0, s1)) {
    out.failure = "its ends are not apart along the spine";
    return;
  }
  // Equal face count with isotropic triangles of edge `size`: a quad w × (aspect·w) is two of
  // them (2 · √3/4 size²).
  const double w_target = params.size * std::sqrt(0.5 * std::sqrt(3.0) / params.max_aspect);
  if (params.target.mode != ProfileMode::Keep) {
    plan_replacement(b, spine, frame, pos, params, s0, s1, w_target, out);
    return;
  }
  const bool open_profile = is_open_profile(frame.kind), long_arc = wants_long_arc(b);
  std::size_t n = open_profile ? 2 : 3;
  double length_angle_max = 0;  // largest rho·angle over the sampled ribs
  constexpr int kSamples = 16;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = s0 + (s1 - s0) * (0.5 + i) / (kSamples + 1);
    double angle = kTwoPi, rho = 0;
    if (open_profile) {
      Arc a;
      if (!rib_arc(spine, frame, pos, s, long_arc, a)) {
        out.failure = "a rib does not reach both rims on the fitted circle";
        return;
      }
      angle = std::abs(a.angle);
      rho = std::max(a.r0, a.r1);
    } else {
      Vec3 c, t;
      double r;
      spine.at(s, c, t, r);
      rho = std::abs(r);
    }
    length_angle_max = std::max(length_angle_max, rho * angle);
    n = std::max({n, static_cast<std::size_t>(std::ceil(angle / params.max_jump_rad - 1e-9)),
                  static_cast<std::size_t>(std::ceil(rho * angle / w_target - 1e-9))});
  }
  // A profile shorter than the size is under the surrounding mesh's resolution: a grid there
  // would be far finer than its neighbours (left to remesh, as if it were a rounded edge).
  if (length_angle_max < params.size) {
    out.failure = "its profile is shorter than the size";
    return;
  }
  out.segments = n;
  set_spacing(spine, frame, params, s0, s1, length_angle_max / static_cast<double>(n), out);
}

void trim_rim_jogs(const Blend& b, const Spine& spine, BlendFrame& f, const std::vector<Vec3>& pos, double max_angle) {
  if (f.kind != BlendFrame::Kind::Fillet) return;
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, f, pos, s0, s1)) return;
  const bool long_arc = wants_long_arc(b);
  const double lo = s0 + 0.1 * (s1 - s0), hi = s1 - 0.1 * (s1 - s0);
  // A rim vertex is a jog when, seen in the nearest inner rib's plane, it is more than max_angle
  // up the arc from its rim.
  auto jog = [&](int v, bool side1) {
    const Vec3& p = pos[static_cast<std::size_t>(v)];
    Arc a;
    // The rib nearest p whose plane meets both rims on the circle: near a jagged or slanted end
    // the untrimmed rims do not, so the rib moves towards the middle of the spine.
    const double mid = 0.5 * (s0 + s1);
    double s = std::clamp(spine.param(p), lo, hi);
    bool found = false;
    for (int k = 0; k < 6 && !found; ++k, s = 0.5 * (s + mid)) found = rib_arc(spine, f, pos, s, long_arc, a);
    if (!found) return false;
    Vec3 d = p - a.centre;
    d -= OpenMesh::dot(d, a.tangent) * a.tangent;
    const double theta = std::atan2(OpenMesh::dot(OpenMesh::cross(a.e0, d), a.tangent), OpenMesh::dot(a.e0, d));
    return (side1 ? std::abs(theta - a.angle) : std::abs(theta)) > max_angle;
  };
  while (f.rim0.size() > 2 && jog(f.rim0[0], false)) {
    f.rim0.erase(f.rim0.begin());
    f.end0.insert(f.end0.begin(), f.rim0[0]);
  }
  while (f.rim0.size() > 2 && jog(f.rim0.back(), false)) {
    f.rim0.pop_back();
    f.end1.insert(f.end1.begin(), f.rim0.back());
  }
  while (f.rim1.size() > 2 && jog(f.rim1[0], true)) {
    f.rim1.erase(f.rim1.begin());
    f.end0.push_back(f.rim1[0]);
  }
  while (f.rim1.size() > 2 && jog(f.rim1.back(), true)) {
    f.rim1.pop_back();
    f.end1.push_back(f.rim1.back());
  }
  // The other way round: an end that first runs on along its rim (a strip grown a ring into a
  // vertex blend) hands those vertices to the rim, so the end stitch starts across the strip.
  while (f.end0.size() > 2 && !jog(f.end0[1], false)) {
    f.end0.erase(f.end0.begin());
    f.rim0.insert(f.rim0.begin(), f.end0[0]);
  }
  while (f.end0.size() > 2 && !jog(f.end0[f.end0.size() - 2], true)) {
    f.end0.pop_back();
    f.rim1.insert(f.rim1.begin(), f.end0.back());
  }
  while (f.end1.size() > 2 && !jog(f.end1[1], false)) {
    f.end1.erase(f.end1.begin());
    f.rim0.push_back(f.end1[0]);
  }
  while (f.end1.size() > 2 && !jog(f.end1[f.end1.size() - 2], true)) {
    f.end1.pop_back();
    f.rim1.push_back(f.end1.back());
  }
}

namespace {

BlendPatch build_once(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                      const std::vector<Vec3>& normals, const BlendPatch& plan, std::size_t drop0, std::size_t drop1) {
  BlendPatch p;
  p.segments = plan.segments;
  p.target = plan.target;
  p.counts = plan.counts;
  const bool replaced = plan.target.mode != ProfileMode::Keep;
  const bool dropping = !is_closed_spine(frame.kind);
  p.ribs = dropping ? plan.ribs - drop0 - drop1 : plan.ribs;
  p.spacing = plan.spacing;
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, frame, pos, s0, s1)) {
    p.failure = "its ends are not apart along the spine";
    return p;
  }
  const std::size_t n = p.segments, J = p.ribs;
  const bool open_profile = is_open_profile(frame.kind), closed_spine = is_closed_spine(frame.kind);
  const bool long_arc = wants_long_arc(b);
  const std::size_t rows = open_profile ? n - 1 : n;  // new samples per rib
  auto rib_s = [&](std::size_t j) { return closed_spine ? s0 + (s1 - s0) * static_cast<double>(j) / static_cast<double>(J)
                                                        : s0 + p.spacing * static_cast<double>(j + 1 + drop0); };
  // Closed profiles: a reference direction carried from rib to rib (parallel transport), its
  // turn around a closed spine spread evenly so the last rib meets the first.
  std::vector<Vec3> ref(J);
  std::vector<Vec3> centres(J), tangents(J);
  std::vector<double> radii(J);
  for (std::size_t j = 0; j < J; ++j) spine.at(rib_s(j), centres[j], tangents[j], radii[j]);
  if (!open_profile) {
    Vec3 v;
    plane_basis(tangents[0], ref[0], v);
    for (std::size_t j = 1; j < J; ++j) {
      Vec3 e = ref[j - 1] - OpenMesh::dot(ref[j - 1], tangents[j]) * tangents[j];
      ref[j] = e.norm() > 0 ? e.normalized() : ref[j - 1];
    }
    if (closed_spine) {
      Vec3 e = ref[J - 1] - OpenMesh::dot(ref[J - 1], tangents[0]) * tangents[0];
      e.normalize();
      const double twist = std::atan2(OpenMesh::dot(OpenMesh::cross(e, ref[0]), tangents[0]), OpenMesh::dot(e, ref[0]));
      for (std::size_t j = 1; j < J; ++j) ref[j] = rotate(ref[j], tangents[j], twist * static_cast<double>(j) / static_cast<double>(J));
    }
  }
  p.points.reserve(J * rows);
  std::vector<Arc> arcs(J);
  for (std::size_t j = 0; j < J; ++j) {
    const double sign = radii[j] >= 0 ? 1 : -1;
    if (open_profile) {
      Arc& a = arcs[j];
      if (!rib_arc(spine, frame, pos, rib_s(j), long_arc, a)) {
        p.failure = "a rib does not reach both rims on the fitted circle";
        return p;
      }
      if (replaced) {
        NewProfile np;
        if (!np.set(rib_geometry(a), plan.target, p.failure)) return p;
        // The largest normal jump: the crease (Sharp), the arc's step (Radius), none (Chamfer).
        const ProfileMode mode = plan.target.mode;
        p.step_rad = std::max(p.step_rad, mode == ProfileMode::Sharp    ? np.turn()
                                          : mode == ProfileMode::Radius ? np.arc_angle() / static_cast<double>(plan.counts.part[1])
                                                                        : 0.0);
        for (std::size_t k = 1; k < n; ++k) {
          Vec3 nk;
          p.points.push_back(profile_sample(np, plan.counts, k, nk));
          p.normals.push_back(nk);
        }
        continue;
      }
      p.step_rad = std::max(p.step_rad, std::abs(a.angle) / static_cast<double>(n));
      for (std::size_t k = 1; k < n; ++k) {
        const double w = static_cast<double>(k) / static_cast<double>(n);
        const Vec3 d = rotate(a.e0, a.tangent, w * a.angle);
        p.points.push_back(a.centre + ((1 - w) * a.r0 + w * a.r1) * d);
        p.normals.push_back(sign * d);
      }
    } else {
      p.step_rad = kTwoPi / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 d = rotate(ref[j], tangents[j], kTwoPi * static_cast<double>(k) / static_cast<double>(n));
        p.points.push_back(centres[j] + std::abs(radii[j]) * d);
        p.normals.push_back(sign * d);
      }
    }
  }
  // g(j, r): the new sample r (0-based) of rib j.
  auto g = [&](std::size_t j, std::size_t r) { return -1 - static_cast<int>(j * rows + r); };
  auto row = [&](std::size_t r) {
    std::vector<int> v;
    for (std::size_t j = 0; j < J; ++j) v.push_back(g(j, r));
    return v;
  };
  auto column = [&](std::size_t j) {
    std::vector<int> v;
    for (std::size_t r = 0; r < rows; ++r) v.push_back(g(j, r));
    return v;
  };
  Stitcher st(p, pos, normals, spine);
  std::size_t unit = 0, end0_from = 0, end1_from = 0;
  auto next_unit = [&] {
    st.orient_from(unit);
    unit = p.tris.size();
  };
  // The grid: quads (j, r) (j+1, r) (j+1, r+1) (j, r+1), all split along the same diagonal.
  const std::size_t jq = closed_spine ? J : J - 1, rq = open_profile ? rows - 1 : rows;
  for (std::size_t j = 0; j < jq; ++j)
    for (std::size_t r = 0; r < rq; ++r) {
      const int A = g(j, r), B = g((j + 1) % J, r), C = g((j + 1) % J, (r + 1) % rows), D = g(j, (r + 1) % rows);
      p.tris.push_back({A, B, D});
      p.tris.push_back({B, C, D});
    }
  next_unit();
  // Sharp: the grid row on the corner is the new feature line.
  const bool sharp = plan.target.mode == ProfileMode::Sharp && open_profile;
  const std::size_t crease_row = sharp ? plan.counts.part[0] - 1 : 0;
  if (sharp)
    for (std::size_t j = 0; j < jq; ++j) p.creases.push_back({g(j, crease_row), g((j + 1) % J, crease_row)});
  // Stitches are only kept from folding (cosine >= 0 with the fitted surface's normal): they are
  // left unlocked, and a later remesh makes them isotropic, as it does the vertex blends.
  p.strip_tris = p.tris.size();
  if (open_profile) {
    if (closed_spine) {
      st.first_that_holds(0.0, [&] { st.merge_loops(frame.rim0, row(0), true); }, [&] { st.zigzag_loops(frame.rim0, row(0)); });
      next_unit();
      st.first_that_holds(0.0, [&] { st.merge_loops(row(rows - 1), frame.rim1, true); },
                          [&] { st.zigzag_loops(row(rows - 1), frame.rim1); });
      next_unit();
    } else {
      // Rim stitches merge by spine position, end stitches by the angle up the end rib's arc.
      std::vector<double> row_s(J);
      for (std::size_t j = 0; j < J; ++j) row_s[j] = rib_s(j);
      auto spine_params = [&](const std::vector<int>& chain) {
        std::vector<double> t;
        for (int v : chain) t.push_back(spine.param(pos[static_cast<std::size_t>(v)]));
        return t;
      };
      auto column_params = [&] {
        std::vector<double> t;
        for (std::size_t r = 0; r < rows; ++r) t.push_back(static_cast<double>(r + 1) / static_cast<double>(n));
        return t;
      };
      auto arc_params = [&](const std::vector<int>& chain, const Arc& a) {
        std::vector<double> t;
        for (int v : chain) {
          Vec3 d = pos[static_cast<std::size_t>(v)] - a.centre;
          d -= OpenMesh::dot(d, a.tangent) * a.tangent;
          double theta = std::atan2(OpenMesh::dot(OpenMesh::cross(a.e0, d), a.tangent), OpenMesh::dot(a.e0, d));
          if (a.angle < 0) theta = -theta;
          t.push_back(std::clamp(theta / std::abs(a.angle), 0.0, 1.0));
        }
        t.front() = 0;
        t.back() = 1;
        return t;
      };
      const double strip_cos = 0.0, end_cos = 0.0;
      st.first_that_holds(strip_cos, [&] { st.merge(frame.rim0, row(0), spine_params(frame.rim0), row_s, 1); },
                          [&] { st.zigzag(frame.rim0, row(0)); });
      next_unit();
      st.first_that_holds(strip_cos, [&] { st.merge(row(rows - 1), frame.rim1, row_s, spine_params(frame.rim1), 1); },
                          [&] { st.zigzag(row(rows - 1), frame.rim1); });
      next_unit();
      auto arc_length = [](const Arc& a) { return 0.5 * (a.r0 + a.r1) * std::abs(a.angle); };
      const std::vector<double> t0 = arc_params(frame.end0, arcs[0]), t1 = arc_params(frame.end1, arcs[J - 1]);
      // Sharp: each end stitch in two halves that meet on the feature line (each half is planar).
      auto split_at_crease = [&](const std::vector<int>& col, const std::vector<int>& end, int crease, bool end_first) {
        const auto it = std::find(end.begin(), end.end(), crease);
        if (!sharp || it == end.begin() || it == end.end() || it + 1 == end.end()) return false;
        const auto ic = it - end.begin();
        const auto rc = static_cast<std::ptrdiff_t>(crease_row);
        const std::vector<int> c0(col.begin(), col.begin() + rc + 1), c1(col.begin() + rc, col.end());
        const std::vector<int> e0(end.begin(), end.begin() + ic + 1), e1(end.begin() + ic, end.end());
        // Merged by the position along the half's own line (a jagged end's jogs cut off as ears),
        // else ear-clipped, else zig-zagged.
        auto half = [&](const std::vector<int>& c, const std::vector<int>& e) {
          // The line's direction (both chains run the same way): the column's, or the end chain's
          // when the column is one sample.
          const std::vector<int>& run = c.size() > 1 ? c : e;
          const Vec3 o = st.point(c.front()), d = (st.point(run.back()) - st.point(run.front())).normalized();
          auto along = [&](const std::vector<int>& chain) {
            std::vector<double> t;
            for (int v : chain) t.push_back(OpenMesh::dot(st.point(v) - o, d));
            return t;
          };
          st.first_that_holds(
              end_cos, [&] { end_first ? st.merge(e, c, along(e), along(c), 1) : st.merge(c, e, along(c), along(e), 1); },
              [&] { end_first ? st.clip(e, c) : st.clip(c, e); }, [&] { end_first ? st.zigzag(e, c) : st.zigzag(c, e); });
          next_unit();
        };
        half(c0, e0);
        half(c1, e1);
        p.creases.push_back({col[crease_row], crease});
        return true;
      };
      end0_from = p.tris.size();
      if (!split_at_crease(column(0), frame.end0, frame.end_crease[0], false)) {
      st.first_that_holds(end_cos, [&] { st.zigzag(column(0), frame.end0); },
                          [&] { st.merge(column(0), frame.end0, column_params(), t0, 0); },
                          [&] { st.merge(column(0), frame.end0, column_params(), t0, arc_length(arcs[0])); });
      next_unit();
      }
      end1_from = p.tris.size();
      if (!split_at_crease(column(J - 1), frame.end1, frame.end_crease[1], true)) {
      st.first_that_holds(end_cos, [&] { st.zigzag(frame.end1, column(J - 1)); },
                          [&] { st.merge(frame.end1, column(J - 1), t1, column_params(), 0); },
                          [&] { st.merge(frame.end1, column(J - 1), t1, column_params(), arc_length(arcs[J - 1])); });
      next_unit();
      }
    }
  } else if (!closed_spine) {
    end0_from = p.tris.size();
    st.first_that_holds(0.0, [&] { st.zigzag_loops(column(0), frame.end0); }, [&] { st.merge_loops(column(0), frame.end0, false); });
    next_unit();
    end1_from = p.tris.size();
    st.first_that_holds(0.0, [&] { st.zigzag_loops(frame.end1, column(J - 1)); }, [&] { st.merge_loops(frame.end1, column(J - 1), false); });
    next_unit();
  }
  // Locks: the grid (but slivers, where ribs crowd on a curved spine or a profile tapers), and the
  // fair rim stitches (tris up to the end stitches).
  constexpr double kGridSliver = 10 * std::numbers::pi / 180;
  const std::size_t rim_end = end0_from > 0 ? end0_from : p.tris.size();
  p.locked.assign(p.tris.size(), 0);
  const double fair_angle = 15 * std::numbers::pi / 180, fair_cos = std::cos(fair_angle);
  for (std::size_t k = 0; k < p.tris.size(); ++k)
    p.locked[k] = (k < p.strip_tris && st.fair(k, kGridSliver, 0.5)) || (open_profile && k < rim_end && st.fair(k, fair_angle, fair_cos));
  std::size_t bad = 0;
  p.failure = st.check(bad);
  if (!p.failure.empty() && !closed_spine && end0_from > 0 && bad >= end0_from) p.bad_end = bad >= end1_from ? 1 : 0;
  return p;
}

}  // namespace

bool profile_at(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos, const ProfileTarget& target,
                double fraction, NewProfile& out, std::string& why) {
  double s0 = 0, s1 = 0;
  Arc a;
  if (!spine_range(spine, frame, pos, s0, s1) || !rib_arc(spine, frame, pos, s0 + fraction * (s1 - s0), wants_long_arc(b), a)) {
    why = "a rib does not reach both rims on the fitted circle";
    return false;
  }
  return out.set(rib_geometry(a), target, why);
}

bool end_profiles(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                  const BlendPatch& plan, NewProfile out[2], std::string& why) {
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, frame, pos, s0, s1) || plan.ribs == 0) {
    why = "its ends are not apart along the spine";
    return false;
  }
  const bool long_arc = wants_long_arc(b);
  const double at[2] = {s0 + plan.spacing, s0 + plan.spacing * static_cast<double>(plan.ribs)};
  for (int e = 0; e < 2; ++e) {
    Arc a;
    if (!rib_arc(spine, frame, pos, at[e], long_arc, a)) {
      why = "an end rib does not reach both rims on the fitted circle";
      return false;
    }
    if (!out[e].set(rib_geometry(a), plan.target, why)) return false;
  }
  return true;
}

BlendPatch build_fishbone(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                          const std::vector<Vec3>& normals, const BlendPatch& plan) {
  // A fold in an end stitch (a jagged end close to the first or last rib): that rib goes, and
  // the stitch gets the room (at most three times per end).
  std::size_t drop[2] = {0, 0};
  for (;;) {
    BlendPatch p = build_once(b, spine, frame, pos, normals, plan, drop[0], drop[1]);
    if (p.failure.empty() || p.bad_end < 0 || drop[p.bad_end] == 3 || p.ribs < 3) return p;
    ++drop[p.bad_end];
  }
}

}  // namespace meshprep::blends
