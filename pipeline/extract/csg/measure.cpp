// Exact deviation of a mesh from a CSG surface: for every sample the closest point of the CSG
// boundary (per-primitive exact closest points kept when they lie on the composite's boundary,
// plus closest points on crease curves of two primitive surfaces), its exact normal, and the
// area-weighted statistics of the normal deviation and distance.
#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/csg.h"
#include "pipeline/extract/csg/detail.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshprep {

using namespace csg_detail;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool point_in(const Compiled& C, int node, const Vec3& x) { return eval_point(C, node, x); }

double box_distance(const Vec3& lo, const Vec3& hi, const Vec3& x) {
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({lo[a] - x[a], 0.0, x[a] - hi[a]});
    s += d * d;
  }
  return std::sqrt(s);
}

struct Measurer {
  const Compiled& C;
  std::vector<double> orient;  // +1, or -1 for a primitive subtracted an odd number of times
  double eps = 0;   // probe offset
  double diag = 1;  // CSG bbox diagonal

  struct Result {
    double distance = kInf;
    std::array<Vec3, 4> n{};
    int normals = 0;
    bool crease = false;
  };

  bool on_boundary(const Vec3& p, const Vec3* ns, int count) const {
    bool seen_in = false, seen_out = false;
    for (int i = 0; i < count; ++i)
      for (double s : {-1.0, 1.0}) {
        (point_in(C, C.root, p + (s * eps) * ns[i]) ? seen_in : seen_out) = true;
        if (seen_in && seen_out) return true;
      }
    if (count == 2) {  // the four quadrants around a crease
      for (double s : {-1.0, 1.0})
        for (double t : {-1.0, 1.0}) (point_in(C, C.root, p + (s * eps) * ns[0] + (t * eps) * ns[1]) ? seen_in : seen_out) = true;
    }
    return seen_in && seen_out;
  }

  // Gradient of a primitive's signed distance at z (unit), with its value.
  double sd_grad(int prim, const Vec3& z, Vec3& g, Vec3& foot) const {
    const SurfacePoint s = prim_closest(C, prim, z);
    const Vec3 dv = z - s.p;
    const double l = dv.norm();
    g = l > 1e-3 * eps ? (s.sd >= 0 ? dv / l : -dv / l) : s.n[0];
    foot = s.p;
    return s.sd;
  }

  // Closest point to x on the intersection curve of the surfaces of prims i and j (Gauss-Newton
  // projection onto both level sets, alternated with a tangent step towards x).
  bool crease_point(int i, int j, const Vec3& x, Vec3& y, Vec3& ni, Vec3& nj) const {
    Vec3 z = x;
    for (int outer = 0; outer < 12; ++outer) {
      for (int it = 0; it < 12; ++it) {
        Vec3 gi, gj, fi, fj;
        const double si = sd_grad(i, z, gi, fi), sj = sd_grad(j, z, gj, fj);
        const double c = OpenMesh::dot(gi, gj), det = 1 - c * c;
        if (det < 1e-8) return false;  // tangent surfaces: no crease
        const double a = (si - c * sj) / det, b = (sj - c * si) / det;
        z = z - a * gi - b * gj;
        if (std::abs(a) + std::abs(b) <= 1e-15 * diag) break;
      }
      Vec3 fi, fj;
      const double si = sd_grad(i, z, ni, fi), sj = sd_grad(j, z, nj, fj);
      if (std::abs(si) > 1e-3 * eps || std::abs(sj) > 1e-3 * eps) {
        if (outer == 11) return false;
      }
      Vec3 t = OpenMesh::cross(ni, nj);
      const double tl = t.norm();
      if (!(tl > 1e-6)) return false;
      t /= tl;
      const double step = OpenMesh::dot(x - z, t);
      z += step * t;
      if (std::abs(step) <= 1e-6 * eps) break;
    }
    Vec3 fi, fj;
    const double si = sd_grad(i, z, ni, fi), sj = sd_grad(j, z, nj, fj);
    if (std::abs(si) > 1e-2 * eps || std::abs(sj) > 1e-2 * eps) return false;
    y = z;
    ni = prim_closest(C, i, z).n[0], nj = prim_closest(C, j, z).n[0];
    return true;
  }

  // Branch and bound over the operation tree: a node's relevant boundary lies in its box (a
  // difference's in its first child's, an intersection's in the boxes' intersection).
  void search(int node, const Vec3& x, const Vec3* nf, Result& best, Result& fallback,
              std::vector<std::pair<double, int>>& near) const {
    const OpNode& op = C.ops[node];
    if (box_distance(op.lo, op.hi, x) >= best.distance) return;
    if (op.type != OpNode::Type::Prim) {
      std::pair<double, int> order[8];
      if (op.kids.size() <= 8) {  // nearer children first
        const std::size_t n = op.kids.size();
        for (std::size_t k = 0; k < n; ++k) order[k] = {box_distance(C.ops[op.kids[k]].lo, C.ops[op.kids[k]].hi, x), op.kids[k]};
        std::sort(order, order + n);
        for (std::size_t k = 0; k < n; ++k) search(order[k].second, x, nf, best, fallback, near);
      } else {
        for (int k : op.kids) search(k, x, nf, best, fallback, near);
      }
      return;
    }
    const int p = op.prim;
    const SurfacePoint s = prim_closest(C, p, x, nf);
    const double d = std::abs(s.sd);
    if (d >= best.distance) return;
    Vec3 ns[3] = {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)};
    for (int k = 0; k < s.normals; ++k) ns[k] = orient[p] * s.n[k];
    Vec3 probe = ns[0];
    if (s.normals > 1) {
      Vec3 sum(0, 0, 0);
      for (int k = 0; k < s.normals; ++k) sum += ns[k];
      probe = sum.norm() > 0 ? sum.normalized() : ns[0];
    }
    if (d < fallback.distance) {
      fallback.distance = d, fallback.normals = s.normals;
      for (int k = 0; k < s.normals; ++k) fallback.n[k] = ns[k];
    }
    if (!on_boundary(s.p, &probe, 1)) {
      near.push_back({d, p});  // hidden: a crease of this primitive may be the closest point
      return;
    }
    best.distance = d, best.normals = s.normals, best.crease = false;
    for (int k = 0; k < s.normals; ++k) best.n[k] = ns[k];
  }

  // nf: the sample's face normal (null for vertices), breaks ties between mesh faces.
  Result closest(const Vec3& x, const Vec3* nf = nullptr) const {
    thread_local std::vector<std::pair<double, int>> near;
    near.clear();
    Result best;
    Result fallback;
    search(C.root, x, nf, best, fallback, near);
    // Creases of two nearby primitive surfaces.
    for (std::size_t a = 0; a < near.size(); ++a)
      for (std::size_t b = a + 1; b < near.size(); ++b) {
        if (near[a].first >= best.distance || near[b].first >= best.distance) continue;
        const int i = near[a].second, j = near[b].second;
        // (A primitive whose own closest point is on the boundary is not in `near`: any crease
        // point of it is at least that far.) The crease lies in both boxes.
        Vec3 lo, hi;
        for (int k = 0; k < 3; ++k)
          lo[k] = std::max(C.prims[i].lo[k], C.prims[j].lo[k]), hi[k] = std::min(C.prims[i].hi[k], C.prims[j].hi[k]);
        if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2] || box_distance(lo, hi, x) >= best.distance) continue;
        Vec3 y, ni, nj;
        if (!crease_point(i, j, x, y, ni, nj)) continue;
        const double d = (x - y).norm();
        if (d >= best.distance) continue;
        const Vec3 ns[2] = {orient[i] * ni, orient[j] * nj};
        if (!on_boundary(y, ns, 2)) continue;
        best.distance = d, best.normals = 2, best.n[0] = ns[0], best.n[1] = ns[1], best.crease = true;
      }
    if (best.normals == 0) return fallback;
    return best;
  }
};

void orientations(const Compiled& C, int node, double sign, std::vector<double>& out) {
  const OpNode& op = C.ops[node];
  if (op.type == OpNode::Type::Prim) {
    out[op.prim] = sign;
    return;
  }
  for (std::size_t k = 0; k < op.kids.size(); ++k)
    orientations(C, op.kids[k], op.type == OpNode::Type::Difference && k > 0 ? -sign : sign, out);
}

}  // namespace

CsgDeviation measure_against_csg(const Mesh& mesh, const CsgTree& tree, const CsgMeasureParams& params) {
  const int spf = params.samples_per_face;
  if (spf != 1 && spf != 4 && spf != 7) throw Error(ExitCode::InvalidJob, "csg measure", "samples_per_face must be 1, 4 or 7");
  if (!(params.boundary_probe_rel > 0) || !(params.boundary_probe_rel <= 1e-3))
    throw Error(ExitCode::InvalidJob, "csg measure", "boundary_probe_rel must be in (0, 1e-3]");
  const Compiled C = compile(tree, true);
  CsgDeviation res;
  const OpNode& root = C.ops[C.root];
  res.bbox_diagonal = (root.hi - root.lo).norm();
  if (!(res.bbox_diagonal > 0) || !std::isfinite(res.bbox_diagonal))
    throw Error(ExitCode::InvalidInput, "csg measure", "the CSG solid is empty");
  res.exact = C.similarity_only;
  Measurer M{C, std::vector<double>(C.prims.size(), 1.0), params.boundary_probe_rel * res.bbox_diagonal,
             res.bbox_diagonal};
  orientations(C, C.root, 1.0, M.orient);

  std::vector<std::array<Vec3, 3>> faces;
  faces.reserve(mesh.n_faces());
  for (const auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    std::array<Vec3, 3> t;
    int k = 0;
    for (const auto v : mesh.fv_range(f))
      if (k < 3) t[k++] = mesh.point(v);
    if (k == 3) faces.push_back(t);
  }
  res.faces = faces.size();
  // Barycentric sample pattern.
  std::vector<std::array<double, 3>> pattern = {{1.0 / 3, 1.0 / 3, 1.0 / 3}};
  if (spf >= 4) pattern.insert(pattern.end(), {{2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}});
  if (spf == 7)
    pattern.insert(pattern.end(), {{5.0 / 12, 5.0 / 12, 1.0 / 6}, {1.0 / 6, 5.0 / 12, 5.0 / 12}, {5.0 / 12, 1.0 / 6, 5.0 / 12}});
  const std::size_t ns = faces.size() * pattern.size();
  res.samples = ns;
  std::vector<double> angle(ns, 0), dist(ns, 0), weight(ns, 0);
  std::vector<char> crease(ns, 0);
  parallel_for_range(ns, [&](std::size_t b, std::size_t e) {
    for (std::size_t s = b; s < e; ++s) {
      const auto& t = faces[s / pattern.size()];
      const auto& w = pattern[s % pattern.size()];
      const Vec3 x = w[0] * t[0] + w[1] * t[1] + w[2] * t[2];
      const Vec3 nf = geom::triangle_normal(t[0], t[1], t[2]);
      weight[s] = geom::triangle_area(t[0], t[1], t[2]) / double(pattern.size());
      const auto r = M.closest(x, &nf);
      dist[s] = r.distance;
      crease[s] = r.crease;
      double a = kInf;
      for (int k = 0; k < r.normals; ++k) a = std::min(a, geom::angle_between(nf, r.n[k]));
      angle[s] = nf.sqrnorm() > 0 && std::isfinite(a) ? geom::rad_to_deg(a) : 0.0;
    }
  }, 64);
  // Vertex distances (for the max).
  std::vector<Vec3> verts;
  for (const auto v : mesh.vertices())
    if (!mesh.status(v).deleted() && !mesh.is_isolated(v)) verts.push_back(mesh.point(v));  // surface vertices only
  std::vector<double> vdist(verts.size(), 0);
  parallel_for_range(verts.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) vdist[i] = M.closest(verts[i]).distance;
  }, 64);

  double total = 0, sq = 0, w1 = 0, w5 = 0, w10 = 0;
  for (std::size_t s = 0; s < ns; ++s) {
    total += weight[s];
    sq += weight[s] * dist[s] * dist[s];
    if (angle[s] > 1) w1 += weight[s];
    if (angle[s] > 5) w5 += weight[s];
    if (angle[s] > 10) w10 += weight[s];
    res.max_distance = std::max(res.max_distance, dist[s]);
    res.normal_max_deg = std::max(res.normal_max_deg, angle[s]);
    res.crease_samples += crease[s] ? 1 : 0;
  }
  for (double d : vdist) res.max_distance = std::max(res.max_distance, d);
  res.area = total;
  if (total > 0) {
    res.share_over_1deg = w1 / total, res.share_over_5deg = w5 / total, res.share_over_10deg = w10 / total;
    res.rms_distance = std::sqrt(sq / total);
    std::vector<std::size_t> idx(ns);
    for (std::size_t i = 0; i < ns; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t l, std::size_t r) { return angle[l] < angle[r]; });
    double acc = 0;
    bool got50 = false;
    for (std::size_t i : idx) {
      acc += weight[i];
      if (!got50 && acc >= 0.5 * total) res.normal_p50_deg = angle[i], got50 = true;
      if (acc >= 0.95 * total) {
        res.normal_p95_deg = angle[i];
        break;
      }
    }
  }
  res.max_distance_rel = res.max_distance / res.bbox_diagonal;
  res.rms_distance_rel = res.rms_distance / res.bbox_diagonal;
  return res;
}

}  // namespace meshprep
