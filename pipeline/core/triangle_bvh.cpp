// Flat BVH over faces in Morton order (Karras 2012's sort-then-split idea with median splits,
// so the tree is balanced and needs no bit tricks) and the self-intersection test on top of it.
// The triangle-triangle test is Möller's interval test (JGT 1997) in double with a length
// tolerance: neither triangle may lie strictly on one side of the other's plane, and their
// intervals on the planes' intersection line must overlap by more than the tolerance, so point
// contact does not count but crossing or contact along a segment does (two walls crossing along
// a mesh edge touch pairwise along segments); coplanar pairs are decided in 2D (proper edge
// crossings or an interior point of one inside the other).
#include "pipeline/core/triangle_bvh.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>

namespace meshprep {

namespace {

constexpr std::uint32_t kLeafSize = 4;

std::uint32_t spread_bits(std::uint32_t x) {  // 10 bits -> every third bit of 30
  x &= 0x3ffu;
  x = (x | (x << 16)) & 0x030000ffu;
  x = (x | (x << 8)) & 0x0300f00fu;
  x = (x | (x << 4)) & 0x030c30c3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

Aabb merge(const Aabb& a, const Aabb& b) {
  Aabb r = a;
  r.lo.minimize(b.lo);
  r.hi.maximize(b.hi);
  return r;
}

}  // namespace

TriangleBvh::TriangleBvh(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles) {
  const std::size_t nf = triangles.size() / 3;
  face_boxes_.resize(nf);
  if (nf == 0) return;
  auto vertex = [&](std::uint32_t v) { return Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]); };
  parallel_for_each_index(nf, [&](std::size_t f) {
    Aabb b{vertex(triangles[3 * f]), vertex(triangles[3 * f])};
    for (int k = 1; k < 3; ++k) b.grow(vertex(triangles[3 * f + k]));
    face_boxes_[f] = b;
  });
  Aabb all = face_boxes_[0];
  for (const Aabb& b : face_boxes_) all = merge(all, b);
  const Vec3 extent = all.hi - all.lo;
  std::vector<std::uint64_t> keys(nf);
  parallel_for_each_index(nf, [&](std::size_t f) {
    const Vec3 c = 0.5 * (face_boxes_[f].lo + face_boxes_[f].hi);
    std::uint32_t code = 0;
    for (int k = 0; k < 3; ++k) {
      const double t = extent[k] > 0 ? (c[k] - all.lo[k]) / extent[k] : 0.0;
      const auto q = static_cast<std::uint32_t>(std::clamp(t * 1023.0, 0.0, 1023.0));
      code |= spread_bits(q) << (2 - k);
    }
    keys[f] = (std::uint64_t{code} << 32) | f;
  });
  std::sort(keys.begin(), keys.end());
  order_.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) order_[i] = static_cast<std::uint32_t>(keys[i] & 0xffffffffu);
  nodes_.reserve(2 * (nf / kLeafSize + 1));
  nodes_.emplace_back();
  build_node(0, 0, static_cast<std::uint32_t>(nf));
}

void TriangleBvh::build_node(std::uint32_t node, std::uint32_t begin, std::uint32_t end) {
  if (end - begin <= kLeafSize) {
    Aabb b = face_boxes_[order_[begin]];
    for (std::uint32_t i = begin + 1; i < end; ++i) b = merge(b, face_boxes_[order_[i]]);
    nodes_[node].box = b;
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
    return;
  }
  const auto left = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[node].first = left;
  nodes_[node].count = 0;
  const std::uint32_t mid = begin + (end - begin) / 2;
  build_node(left, begin, mid);
  build_node(left + 1, mid, end);
  nodes_[node].box = merge(nodes_[left].box, nodes_[left + 1].box);
}

namespace {

double snap(double d, double eps) { return std::abs(d) <= eps ? 0.0 : d; }

// All three vertices strictly on one side of the other plane: no contact at all.
bool one_sided(const double d[3]) {
  return (d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0);
}

// Interval of triangle t (signed distances d to the other plane) on the line direction dir.
void interval_on_line(const std::array<Vec3, 3>& t, const double d[3], const Vec3& dir, double& lo, double& hi) {
  lo = INFINITY;
  hi = -INFINITY;
  auto add = [&](const Vec3& x) {
    const double s = OpenMesh::dot(dir, x);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  };
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (d[i] == 0) add(t[i]);
    if ((d[i] < 0 && d[j] > 0) || (d[i] > 0 && d[j] < 0)) add(t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j])));
  }
}

// 2D helpers on the plane with normal n (drop the dominant axis).
struct Plane2 {
  int u, v;
  explicit Plane2(const Vec3& n) {
    const int w = std::abs(n[0]) >= std::abs(n[1]) && std::abs(n[0]) >= std::abs(n[2]) ? 0 : (std::abs(n[1]) >= std::abs(n[2]) ? 1 : 2);
    u = (w + 1) % 3;
    v = (w + 2) % 3;
  }
  double orient(const Vec3& a, const Vec3& b, const Vec3& c) const {
    return (b[u] - a[u]) * (c[v] - a[v]) - (b[v] - a[v]) * (c[u] - a[u]);
  }
};

// Point strictly inside triangle t (by more than eps from each edge line).
bool strictly_inside(const Plane2& pl, const std::array<Vec3, 3>& t, const Vec3& x, double eps) {
  const double area2 = pl.orient(t[0], t[1], t[2]);
  const double sign = area2 > 0 ? 1.0 : -1.0;
  for (int i = 0; i < 3; ++i) {
    const Vec3& a = t[i];
    const Vec3& b = t[(i + 1) % 3];
    const double len = std::hypot(b[pl.u] - a[pl.u], b[pl.v] - a[pl.v]);
    if (!(sign * pl.orient(a, b, x) > eps * len)) return false;
  }
  return true;
}

bool segments_cross_properly(const Plane2& pl, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double eps) {
  const double lab = std::hypot(b[pl.u] - a[pl.u], b[pl.v] - a[pl.v]);
  const double lcd = std::hypot(d[pl.u] - c[pl.u], d[pl.v] - c[pl.v]);
  const double o1 = pl.orient(a, b, c), o2 = pl.orient(a, b, d);
  const double o3 = pl.orient(c, d, a), o4 = pl.orient(c, d, b);
  return ((o1 > eps * lab && o2 < -eps * lab) || (o1 < -eps * lab && o2 > eps * lab)) &&
         ((o3 > eps * lcd && o4 < -eps * lcd) || (o3 < -eps * lcd && o4 > eps * lcd));
}

bool coplanar_overlap(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, const Vec3& n, double eps) {
  const Plane2 pl(n);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segments_cross_properly(pl, p[i], p[(i + 1) % 3], q[j], q[(j + 1) % 3], eps)) return true;
  const Vec3 cp = (p[0] + p[1] + p[2]) / 3.0, cq = (q[0] + q[1] + q[2]) / 3.0;
  if (strictly_inside(pl, q, cp, eps) || strictly_inside(pl, p, cq, eps)) return true;
  for (int i = 0; i < 3; ++i)
    if (strictly_inside(pl, q, p[i], eps) || strictly_inside(pl, p, q[i], eps)) return true;
  return false;
}

// Segment ab crosses the interior of triangle t transversally.
bool segment_crosses_triangle(const Vec3& a, const Vec3& b, const std::array<Vec3, 3>& t, const Vec3& n, double eps) {
  if (n.sqrnorm() == 0) return false;
  const double da = snap(OpenMesh::dot(n, a - t[0]), eps), db = snap(OpenMesh::dot(n, b - t[0]), eps);
  if (!((da < 0 && db > 0) || (da > 0 && db < 0))) return false;
  const Vec3 x = a + (b - a) * (da / (da - db));
  return strictly_inside(Plane2(n), t, x, eps);
}

// Rotate t (and its vertex indices) so that t[0] is the vertex with index `shared`.
void rotate_to(std::array<Vec3, 3>& t, std::array<std::uint32_t, 3>& idx, std::uint32_t shared) {
  for (int k = 0; k < 3 && idx[0] != shared; ++k) {
    std::rotate(t.begin(), t.begin() + 1, t.end());
    std::rotate(idx.begin(), idx.begin() + 1, idx.end());
  }
}

// Coplanar triangles p, q sharing vertex p[0] == q[0]: near it they are their angular sectors,
// so their interiors overlap iff the sectors' interiors do (a ray or bisector of one lies
// strictly inside the other).
bool sectors_overlap(const Plane2& pl, const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q) {
  auto dir2 = [&](const Vec3& from, const Vec3& to) {
    double x = to[pl.u] - from[pl.u], y = to[pl.v] - from[pl.v];
    const double l = std::hypot(x, y);
    return l > 0 ? std::array<double, 2>{x / l, y / l} : std::array<double, 2>{0, 0};
  };
  auto cross2 = [](const std::array<double, 2>& a, const std::array<double, 2>& b) { return a[0] * b[1] - a[1] * b[0]; };
  auto inside = [&](std::array<double, 2> r1, std::array<double, 2> r2, const std::array<double, 2>& w) {
    if (cross2(r1, r2) < 0) std::swap(r1, r2);
    constexpr double kEps = 1e-12;
    return cross2(r1, w) > kEps && cross2(w, r2) > kEps;
  };
  const auto r1 = dir2(p[0], p[1]), r2 = dir2(p[0], p[2]);
  const auto w1 = dir2(q[0], q[1]), w2 = dir2(q[0], q[2]);
  const std::array<double, 2> bp{r1[0] + r2[0], r1[1] + r2[1]}, bq{w1[0] + w2[0], w1[1] + w2[1]};
  return inside(r1, r2, w1) || inside(r1, r2, w2) || inside(r1, r2, bq) || inside(w1, w2, r1) ||
         inside(w1, w2, r2) || inside(w1, w2, bp);
}

bool cross_with_normals(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, const Vec3& n1, const Vec3& n2,
                        double eps);

bool pair_intersects(const std::array<Vec3, 3>& p0, std::array<std::uint32_t, 3> ip, const Vec3& np,
                     const std::array<Vec3, 3>& q0, std::array<std::uint32_t, 3> iq, const Vec3& nq, double eps) {
  int shared = 0;
  std::uint32_t sv[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (ip[i] == iq[j]) sv[shared++] = ip[i];
  if (shared == 0) return cross_with_normals(p0, q0, np, nq, eps);
  if (shared == 3) return true;  // the same face twice (duplicate), which overlaps fully
  std::array<Vec3, 3> p = p0, q = q0;
  if (shared == 2) {
    // Fold-over: q's free vertex b lies in p's plane on the same side of the shared edge as a.
    std::uint32_t a_idx = 0;
    for (int i = 0; i < 3; ++i)
      if (ip[i] != sv[0] && ip[i] != sv[1]) a_idx = ip[i];
    std::uint32_t b_idx = 0;
    for (int j = 0; j < 3; ++j)
      if (iq[j] != sv[0] && iq[j] != sv[1]) b_idx = iq[j];
    Vec3 a{0, 0, 0}, b{0, 0, 0}, v0{0, 0, 0}, v1{0, 0, 0};
    for (int i = 0; i < 3; ++i) {
      if (ip[i] == a_idx) a = p[i];
      if (ip[i] == sv[0]) v0 = p[i];
      if (ip[i] == sv[1]) v1 = p[i];
      if (iq[i] == b_idx) b = q[i];
    }
    if (np.sqrnorm() == 0 || std::abs(OpenMesh::dot(np, b - v0)) > eps) return false;
    const Vec3 e = v1 - v0;
    const Vec3 sa = OpenMesh::cross(e, a - v0), sb = OpenMesh::cross(e, b - v0);
    return OpenMesh::dot(sa, sb) > 1e-12 * sa.norm() * sb.norm();
  }
  rotate_to(p, ip, sv[0]);
  rotate_to(q, iq, sv[0]);
  if (np.sqrnorm() == 0) return false;
  const bool coplanar = std::abs(OpenMesh::dot(np, q[1] - p[0])) <= eps && std::abs(OpenMesh::dot(np, q[2] - p[0])) <= eps;
  if (coplanar) return sectors_overlap(Plane2(np), p, q);
  return segment_crosses_triangle(p[1], p[2], q, nq, eps) || segment_crosses_triangle(q[1], q[2], p, np, eps);
}

bool cross_with_normals(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, const Vec3& n1, const Vec3& n2,
                        double eps) {
  if (n1.sqrnorm() == 0 || n2.sqrnorm() == 0) return false;  // degenerate faces are reported separately
  double dq[3], dp[3];
  for (int k = 0; k < 3; ++k) {
    dq[k] = snap(OpenMesh::dot(n1, q[k] - p[0]), eps);
    dp[k] = snap(OpenMesh::dot(n2, p[k] - q[0]), eps);
  }
  if (dq[0] == 0 && dq[1] == 0 && dq[2] == 0) return coplanar_overlap(p, q, n1, eps);
  if (one_sided(dq) || one_sided(dp)) return false;
  Vec3 dir = OpenMesh::cross(n1, n2);
  const double len = dir.norm();
  if (len < 1e-12) return coplanar_overlap(p, q, n1, eps);
  dir /= len;
  double lo1, hi1, lo2, hi2;
  interval_on_line(p, dp, dir, lo1, hi1);
  interval_on_line(q, dq, dir, lo2, hi2);
  return std::min(hi1, hi2) - std::max(lo1, lo2) > eps;
}

}  // namespace

bool triangles_cross(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, double eps) {
  return cross_with_normals(p, q, geom::triangle_normal(p[0], p[1], p[2]), geom::triangle_normal(q[0], q[1], q[2]), eps);
}

SelfIntersections find_self_intersections(const std::vector<double>& positions,
                                          const std::vector<std::uint32_t>& triangles, std::size_t max_examples,
                                          const std::vector<std::uint8_t>* only, const std::atomic<bool>* cancel) {
  const TriangleBvh bvh(positions, triangles);
  const std::size_t nf = bvh.face_count();
  auto corners = [&](std::uint32_t f) {
    std::array<Vec3, 3> t;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = triangles[3 * f + k];
      t[k] = Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    }
    return t;
  };
  std::vector<Vec3> normals(nf);
  parallel_for_each_index(nf, [&](std::size_t f) {
    const auto t = corners(static_cast<std::uint32_t>(f));
    normals[f] = geom::triangle_normal(t[0], t[1], t[2]);
  });
  auto indices = [&](std::uint32_t f) {
    return std::array<std::uint32_t, 3>{triangles[3 * f], triangles[3 * f + 1], triangles[3 * f + 2]};
  };
  auto join = [max_examples](SelfIntersections a, const SelfIntersections& b) {
    a.pairs += b.pairs;
    for (const auto& e : b.examples)
      if (a.examples.size() < max_examples) a.examples.push_back(e);
    return a;
  };
  SelfIntersections result = parallel_reduce_range(
      nf, SelfIntersections{},
      [&](std::size_t begin, std::size_t end) {
        SelfIntersections local;
        for (std::size_t i = begin; i < end; ++i) {
          if (cancel && cancel->load(std::memory_order_relaxed)) break;
          if (only && !(*only)[i]) continue;
          const auto fi = static_cast<std::uint32_t>(i);
          const std::array<Vec3, 3> p = corners(fi);
          double longest = std::max({(p[1] - p[0]).norm(), (p[2] - p[1]).norm(), (p[0] - p[2]).norm()});
          const double eps = 1e-10 * longest;
          Aabb box = bvh.face_box(fi);
          box.lo -= Vec3(eps, eps, eps);
          box.hi += Vec3(eps, eps, eps);
          bvh.for_each_overlap(box, [&](std::uint32_t fj) {
            // Each pair once: from its smaller face, or from its only marked face.
            if (fj == fi || (fj < fi && (!only || (*only)[fj]))) return;
            if (pair_intersects(p, indices(fi), normals[fi], corners(fj), indices(fj), normals[fj], eps)) {
              ++local.pairs;
              if (local.examples.size() < max_examples) local.examples.emplace_back(fi, fj);
            }
          });
        }
        return local;
      },
      join, 256);
  std::sort(result.examples.begin(), result.examples.end());
  return result;
}

}  // namespace meshprep
