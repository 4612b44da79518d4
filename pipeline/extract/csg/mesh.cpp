// Mesh primitives of a CSG tree: crossings of an axis-parallel line with a closed triangle
// mesh (world coordinates), inside = parity. The 2D point-in-triangle test is watertight: every
// edge function is computed from the edge's end points in a canonical (lexicographic) order, so
// the two triangles sharing an edge see exactly opposite values, and a zero value takes the
// sign of a fixed symbolic perturbation of the line (x + ε, y + ε²): a line through an edge or
// a vertex is counted by exactly one of the triangles around it.
#include "pipeline/core/error.h"
#include "pipeline/extract/csg/detail.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshprep::csg_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Edge function of (p -> q) at x in 2D, exactly antisymmetric in (p, q), never 0 after the
// symbolic perturbation: returns the value and its effective sign.
inline double edge_fn(double px, double py, double qx, double qy, double x, double y, int& sign) {
  const bool swap = px > qx || (px == qx && py > qy);
  if (swap) std::swap(px, qx), std::swap(py, qy);
  double e = (qx - px) * (y - py) - (qy - py) * (x - px);
  int s = e > 0 ? 1 : e < 0 ? -1 : 0;
  if (s == 0) {  // x -> x + ε, y -> y + ε²: e changes by -(qy - py) ε + (qx - px) ε²
    s = (qy - py) < 0 ? 1 : (qy - py) > 0 ? -1 : (qx - px) > 0 ? 1 : (qx - px) < 0 ? -1 : 0;
  }
  if (swap) e = -e, s = -s;
  sign = s;
  return e;
}

}  // namespace

void build_mesh_bins(MeshData& m) {
  const std::size_t nt = m.normal.size();
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    auto& B = m.bins[a];
    double lb = kInf, hb = -kInf, lc = kInf, hc = -kInf;
    for (const Vec3& v : m.tri) lb = std::min(lb, v[b]), hb = std::max(hb, v[b]), lc = std::min(lc, v[c]), hc = std::max(hc, v[c]);
    const double wb = std::max(hb - lb, 1e-300), wc = std::max(hc - lc, 1e-300);
    // About one triangle per bin, at most 1024 x 1024 bins.
    const double cell = std::max({std::sqrt(wb * wc / std::max<double>(1.0, double(nt))), wb / 1024, wc / 1024});
    B.lo_b = lb, B.lo_c = lc, B.inv_cell = 1 / cell;
    B.nb = std::clamp(static_cast<int>(wb / cell) + 1, 1, 1025);
    B.nc = std::clamp(static_cast<int>(wc / cell) + 1, 1, 1025);
    auto range = [&](std::size_t t, int& b0, int& b1, int& c0, int& c1) {
      double mnb = kInf, mxb = -kInf, mnc = kInf, mxc = -kInf;
      for (int k = 0; k < 3; ++k) {
        const Vec3& v = m.tri[3 * t + k];
        mnb = std::min(mnb, v[b]), mxb = std::max(mxb, v[b]), mnc = std::min(mnc, v[c]), mxc = std::max(mxc, v[c]);
      }
      b0 = std::clamp(static_cast<int>((mnb - lb) * B.inv_cell), 0, B.nb - 1);
      b1 = std::clamp(static_cast<int>((mxb - lb) * B.inv_cell), 0, B.nb - 1);
      c0 = std::clamp(static_cast<int>((mnc - lc) * B.inv_cell), 0, B.nc - 1);
      c1 = std::clamp(static_cast<int>((mxc - lc) * B.inv_cell), 0, B.nc - 1);
    };
    B.offset.assign(std::size_t(B.nb) * B.nc + 1, 0);
    for (std::size_t t = 0; t < nt; ++t) {
      int b0, b1, c0, c1;
      range(t, b0, b1, c0, c1);
      for (int j = c0; j <= c1; ++j)
        for (int i = b0; i <= b1; ++i) ++B.offset[std::size_t(j) * B.nb + i + 1];
    }
    for (std::size_t i = 1; i < B.offset.size(); ++i) B.offset[i] += B.offset[i - 1];
    if (B.offset.back() > (std::size_t(1) << 31))
      throw Error(ExitCode::ResourceLimit, "csg", "a mesh primitive needs too many line bins");
    B.items.resize(B.offset.back());
    std::vector<std::uint32_t> fill(B.offset.begin(), B.offset.end() - 1);
    for (std::size_t t = 0; t < nt; ++t) {
      int b0, b1, c0, c1;
      range(t, b0, b1, c0, c1);
      for (int j = c0; j <= c1; ++j)
        for (int i = b0; i <= b1; ++i) B.items[fill[std::size_t(j) * B.nb + i]++] = static_cast<std::uint32_t>(t);
    }
  }
}

void orient_mesh_normals(MeshData& m) {
  // Inside is parity, so the soup's winding is not trusted: each triangle's normal is made to
  // point out of the solid, probed at its centroid (an interior point of the triangle).
  double lo = kInf, hi = -kInf;
  for (const Vec3& v : m.tri) lo = std::min({lo, v[0], v[1], v[2]}), hi = std::max({hi, v[0], v[1], v[2]});
  const double eps = 1e-9 * std::max(hi - lo, 1e-300);
  for (std::size_t t = 0; t < m.normal.size(); ++t) {
    const Vec3 c = (m.tri[3 * t] + m.tri[3 * t + 1] + m.tri[3 * t + 2]) / 3;
    if (mesh_contains(m, c + eps * m.normal[t]) && !mesh_contains(m, c - eps * m.normal[t])) m.normal[t] = -m.normal[t];
  }
}

void mesh_line(const MeshData& m, int axis, const Vec3& o, double h, std::vector<Ival>& out, std::vector<Hit>& hits) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  const auto& B = m.bins[axis];
  const double fb = (o[b] - B.lo_b) * B.inv_cell, fc = (o[c] - B.lo_c) * B.inv_cell;
  if (!(fb >= 0) || !(fc >= 0) || fb >= B.nb || fc >= B.nc) return;
  const std::size_t bin = std::size_t(static_cast<int>(fc)) * B.nb + static_cast<int>(fb);
  hits.clear();
  const double x = o[b], y = o[c];
  for (std::uint32_t k = B.offset[bin]; k < B.offset[bin + 1]; ++k) {
    const std::uint32_t t = B.items[k];
    const Vec3& p0 = m.tri[3 * t];
    const Vec3& p1 = m.tri[3 * t + 1];
    const Vec3& p2 = m.tri[3 * t + 2];
    int s0, s1, s2;
    const double e0 = edge_fn(p1[b], p1[c], p2[b], p2[c], x, y, s0);  // opposite p0
    const double e1 = edge_fn(p2[b], p2[c], p0[b], p0[c], x, y, s1);
    const double e2 = edge_fn(p0[b], p0[c], p1[b], p1[c], x, y, s2);
    if (!((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0))) continue;
    const double sum = e0 + e1 + e2;
    if (sum == 0) continue;  // the line lies in the triangle's plane
    const double pa = (e0 * p0[axis] + e1 * p1[axis] + e2 * p2[axis]) / sum;
    hits.push_back({(pa - o[axis]) / h, m.normal[t], static_cast<std::int32_t>(t)});
  }
  if (hits.size() < 2) return;
  std::sort(hits.begin(), hits.end(), [](const Hit& l, const Hit& r) { return l.t < r.t; });
  const std::size_t first = out.size();
  for (std::size_t i = 0; i + 1 < hits.size(); i += 2) {
    Hit in = hits[i], ou = hits[i + 1];
    if (in.n[axis] > 0) in.n = -in.n;  // orientation-independent: entering faces against the line
    if (ou.n[axis] < 0) ou.n = -ou.n;
    if (!(ou.t > in.t)) continue;
    if (out.size() > first && out.back().out.t >= in.t) {
      out.back().out = ou;  // touching pieces merge
      continue;
    }
    out.push_back({in, ou});
  }
}

bool mesh_contains(const MeshData& m, const Vec3& x) {
  thread_local std::vector<Ival> iv;
  thread_local std::vector<Hit> hits;
  iv.clear();
  mesh_line(m, 0, x, 1.0, iv, hits);
  for (const Ival& i : iv)
    if (i.in.t <= 0 && 0 <= i.out.t) return true;
  return false;
}

}  // namespace meshprep::csg_detail
