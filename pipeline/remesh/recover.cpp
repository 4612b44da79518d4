// Feature recovery of the remesh stage: chamfered (aliased) sharp edges — marching-cubes or
// marching-tetrahedra output, where a sharp edge is cut into a band of faces with in-between
// normals — get their sharp edge back (Vorsatz et al. 2001 snapping and flipping; the feature
// point of Kobbelt et al. 2001's extended marching cubes). Per face: cluster the normals of its
// neighbourhood (greedy, largest faces first); when two or three flat clusters (all normals within
// 2° of their mean, all centroids on the mean plane) differ by at least recovery_edge_angle_deg
// and the face belongs to none of them while its vertices lie on them, it is a band face. The intersection of the clusters'
// planes closest to its centroid is the least-squares point with the small eigenvalues of the
// normal matrix dropped (rank 2: a point on the edge line, rank 3: the corner). A rank-2 band face
// is split 1→3 at its point; a rank-3 point is snapped to the nearest band vertex (one vertex per
// corner). Edges are then flipped wherever that lowers the normal jumps across the four outer edges
// of their quad, which lays the new edges along the recovered line.
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/remesh/detail.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <map>

namespace meshprep::remesh_detail {

namespace {

struct FacePoint {
  Vec3 x{0, 0, 0};
  int rank = 0;  // 0 = not a band face
};

struct Cluster {
  Vec3 seed, sum;
  double area = 0;
  int first = 0, count = 0;
};

// The band test and feature point of face fi (see the header comment).
FacePoint feature_point(const Mesh& m, std::size_t fi, const std::vector<Vec3>& normal, const std::vector<double>& area,
                        const std::vector<Vec3>& centroid, const RemeshParams& p, std::vector<int>& nb,
                        std::vector<int>& order, std::vector<int>& member) {
  const FaceHandle f(static_cast<int>(fi));
  // Cheap exit: two planes at least recovery_edge_angle_deg apart need a face around this one
  // turned by at least half of it (a band face touches both planes).
  {
    const double cos_half = std::cos(0.5 * geom::deg_to_rad(p.recovery_edge_angle_deg));
    bool spread = false;
    for (auto v : m.fv_range(f))
      for (auto g : m.vf_range(v)) spread |= OpenMesh::dot(normal[g.idx()], normal[fi]) < cos_half;
    if (!spread) return FacePoint{};
  }
  nb.clear();
  double mean_len = 0;
  int nl = 0;
  for (auto v : m.fv_range(f))
    for (auto w : m.vv_range(v)) {
      for (auto g : m.vf_range(w)) nb.push_back(g.idx());
      mean_len += (m.point(v) - m.point(w)).norm();
      ++nl;
    }
  mean_len /= std::max(nl, 1);
  std::sort(nb.begin(), nb.end());
  nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  order = nb;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return area[a] > area[b]; });
  const double cos_join = std::cos(geom::deg_to_rad(p.recovery_cluster_angle_deg));
  Cluster cl[8];
  int ncl = 0;
  member.assign(order.size(), -1);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Vec3& n = normal[order[i]];
    if (!(area[order[i]] > 0)) continue;
    int c = -1;
    for (int k = 0; k < ncl && c < 0; ++k)
      if (OpenMesh::dot(n, cl[k].seed) >= cos_join) c = k;
    if (c < 0) {
      if (ncl == 8) continue;
      c = ncl++;
      cl[c].seed = n;
      cl[c].sum = Vec3(0, 0, 0);
    }
    cl[c].sum += area[order[i]] * n;
    cl[c].area += area[order[i]];
    ++cl[c].count;
    member[i] = c;
  }
  // Flat clusters: every member within 2° of the mean normal and on the mean plane.
  const double cos_flat = std::cos(geom::deg_to_rad(2.0));
  Vec3 mean[8];
  double offset[8];
  bool flat[8];
  for (int k = 0; k < ncl; ++k) {
    mean[k] = cl[k].sum.normalized();
    double d = 0;
    for (std::size_t i = 0; i < order.size(); ++i)
      if (member[i] == k) d += area[order[i]] * OpenMesh::dot(mean[k], centroid[order[i]]);
    offset[k] = d / cl[k].area;
    flat[k] = cl[k].count >= 2;
    for (std::size_t i = 0; i < order.size() && flat[k]; ++i)
      if (member[i] == k)
        flat[k] = OpenMesh::dot(normal[order[i]], mean[k]) >= cos_flat &&
                  std::abs(OpenMesh::dot(mean[k], centroid[order[i]]) - offset[k]) <= 0.01 * mean_len;
  }
  // Planes: the largest flat cluster A; then B, the flat cluster turned furthest from A (by at
  // least recovery_edge_angle_deg, at most 150°, at least a tenth of A's area), so a flat band of
  // in-between normals is never taken for B; then, for a corner, C: the flat cluster furthest off
  // the A-B pencil (at least recovery_edge_angle_deg off it), for the same reason.
  const double sin_edge = std::sin(geom::deg_to_rad(p.recovery_edge_angle_deg));
  const double cos_edge = std::cos(geom::deg_to_rad(p.recovery_edge_angle_deg));
  const double cos_max = std::cos(geom::deg_to_rad(150.0));
  int chosen[3], nc = 0;
  for (int k = 0; k < ncl; ++k)
    if (flat[k] && (nc == 0 || cl[k].area > cl[chosen[0]].area)) chosen[0] = k, nc = 1;
  if (nc == 1) {
    int best = -1;
    for (int k = 0; k < ncl; ++k) {
      const double d = OpenMesh::dot(mean[k], mean[chosen[0]]);
      if (!flat[k] || k == chosen[0] || d > cos_edge || d < cos_max || cl[k].area < 0.1 * cl[chosen[0]].area) continue;
      if (best < 0 || d < OpenMesh::dot(mean[best], mean[chosen[0]])) best = k;
    }
    if (best >= 0) chosen[nc++] = best;
  }
  if (nc == 2) {
    const Vec3 axis = OpenMesh::cross(mean[chosen[0]], mean[chosen[1]]).normalized();
    int best = -1;
    for (int k = 0; k < ncl; ++k) {
      if (!flat[k] || k == chosen[0] || k == chosen[1] || std::abs(OpenMesh::dot(mean[k], axis)) < sin_edge) continue;
      if (cl[k].area < 0.1 * cl[chosen[0]].area) continue;
      if (best < 0 || std::abs(OpenMesh::dot(mean[k], axis)) > std::abs(OpenMesh::dot(mean[best], axis))) best = k;
    }
    if (best >= 0) chosen[nc++] = best;
  }
  FacePoint out;
  if (nc < 2) return out;
  // The face is a band face: in none of the planes and its normal inside the cone of the planes'
  // normals (n = Σ α_k n_k, all α_k > -0.05, at least two > 0.05).
  int own = -1;
  for (std::size_t i = 0; i < order.size(); ++i)
    if (std::size_t(order[i]) == fi) own = member[i];
  for (int j = 0; j < nc; ++j)
    if (own == chosen[j] || OpenMesh::dot(normal[fi], mean[chosen[j]]) >= cos_join) return out;
  // Every vertex of a band face lies on one of the planes (a chamfer cuts the sharp edge, it does
  // not round it: a blend's vertices lie off the planes of its flat neighbours).
  for (auto v : m.fv_range(f)) {
    bool on_plane = false;
    for (int j = 0; j < nc && !on_plane; ++j)
      on_plane = std::abs(OpenMesh::dot(mean[chosen[j]], m.point(v)) - offset[chosen[j]]) <= 0.01 * mean_len;
    if (!on_plane) return out;
  }
  {
    Eigen::Matrix<double, 3, Eigen::Dynamic> N(3, nc);
    for (int j = 0; j < nc; ++j) N.col(j) = Eigen::Vector3d(mean[chosen[j]][0], mean[chosen[j]][1], mean[chosen[j]][2]);
    const Eigen::Vector3d nf(normal[fi][0], normal[fi][1], normal[fi][2]);
    const Eigen::VectorXd alpha = N.colPivHouseholderQr().solve(nf);
    if ((N * alpha - nf).norm() > 0.1) return out;
    int positive = 0;
    for (int j = 0; j < nc; ++j) {
      if (alpha(j) < -0.05) return out;
      positive += alpha(j) > 0.05;
    }
    if (positive < 2) return out;
  }
  // Least squares around the centroid: M = Σ n nᵀ, rhs = Σ n (d − n·c); drop eigenvalues < 0.1 λmax.
  const Vec3 c = centroid[fi];
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int j = 0; j < nc; ++j) {
    const Eigen::Vector3d n(mean[chosen[j]][0], mean[chosen[j]][1], mean[chosen[j]][2]);
    M += n * n.transpose();
    rhs += n * (offset[chosen[j]] - OpenMesh::dot(mean[chosen[j]], c));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  const double lmax = es.eigenvalues()(2);
  Eigen::Vector3d dx = Eigen::Vector3d::Zero();
  int rank = 0;
  for (int i = 0; i < 3; ++i) {
    const double l = es.eigenvalues()(i);
    if (l < 0.1 * lmax) continue;
    ++rank;
    dx += (es.eigenvectors().col(i).dot(rhs) / l) * es.eigenvectors().col(i);
  }
  if (rank < 2) return out;
  const Vec3 d(dx(0), dx(1), dx(2));
  if (!(d.norm() <= p.recovery_max_move * mean_len)) return out;
  out.x = c + d;
  out.rank = rank;
  return out;
}

// Sum of the normal jumps across the outer edges of the quad of edge e, for the current diagonal.
double outer_jumps(const Mesh& m, EdgeHandle e) {
  double sum = 0;
  for (int k = 0; k < 2; ++k) {
    const HalfedgeHandle h = m.halfedge_handle(e, k);
    const FaceHandle f = m.face_handle(h);
    const Vec3 n = m.calc_face_normal(f);
    for (HalfedgeHandle g : {m.next_halfedge_handle(h), m.prev_halfedge_handle(h)}) {
      const FaceHandle o = m.opposite_face_handle(g);
      if (o.is_valid()) sum += geom::angle_between(n, m.calc_face_normal(o));
    }
  }
  return sum;
}

bool quad_ok_after_flip(const Mesh& m, EdgeHandle e) {
  const EdgeQuad q = edge_quad(m, e);
  const Vec3 a = m.point(q.a), b = m.point(q.b), c = m.point(q.c), d = m.point(q.d);
  const double min_angle = geom::deg_to_rad(2.0);
  return geom::triangle_angles(c, d, a).min() > min_angle && geom::triangle_angles(d, c, b).min() > min_angle &&
         OpenMesh::dot(geom::triangle_normal(c, d, a), geom::triangle_normal(d, c, b)) > -0.5;
}


// Largest angle between the normals of two faces sharing an edge (rad).
double max_dihedral(const Mesh& m) {
  std::vector<Vec3> n(m.n_faces());
  for (auto f : m.faces()) n[f.idx()] = m.calc_face_normal(f);
  double worst = 0;
  for (auto e : m.edges()) {
    if (m.is_boundary(e)) continue;
    const FaceHandle a = m.face_handle(m.halfedge_handle(e, 0)), b = m.face_handle(m.halfedge_handle(e, 1));
    worst = std::max(worst, geom::angle_between(n[a.idx()], n[b.idx()]));
  }
  return worst;
}

std::size_t recover_once(Mesh& m, const RemeshParams& p, RemeshResult& r, std::vector<VertexHandle>& corner_vertices,
                         Mesh& snapshot, double& fold_limit);

}  // namespace

// Recovery with a safety net: when it leaves a fold (two neighbouring faces turned by more than
// max(135°, the input's largest turn)), the mesh is restored and nothing counts as recovered.
std::size_t recover_features(Mesh& m, const RemeshParams& p, RemeshResult& r, std::vector<VertexHandle>& corners) {
  Mesh before;
  double limit = 0;
  corners.clear();
  const std::size_t moved = recover_once(m, p, r, corners, before, limit);
  if (moved && max_dihedral(m) > limit) {
    m = std::move(before);
    corners.clear();
    r.recovered_feature_vertices = r.recovered_corners = r.recovery_flips = 0;
    r.recovery_rejected = true;
    return 0;
  }
  return moved;
}

namespace {

// Snapshot and fold limit are taken only when there is something to recover (after the
// read-only band detection), so a mesh without chamfers is never copied.
std::size_t recover_once(Mesh& m, const RemeshParams& p, RemeshResult& r, std::vector<VertexHandle>& corner_vertices,
                         Mesh& snapshot, double& fold_limit) {
  const std::size_t nf = m.n_faces();
  std::vector<Vec3> normal(nf), centroid(nf);
  std::vector<double> area(nf);
  parallel_for_each_index(nf, [&](std::size_t i) {
    Vec3 q[3];
    int k = 0;
    for (auto v : m.fv_range(FaceHandle(static_cast<int>(i)))) q[k++] = m.point(v);
    normal[i] = geom::triangle_normal(q[0], q[1], q[2]);
    area[i] = geom::triangle_area(q[0], q[1], q[2]);
    centroid[i] = (q[0] + q[1] + q[2]) / 3.0;
  });
  std::vector<FacePoint> fp(nf);
  parallel_for_range(nf, [&](std::size_t b, std::size_t e) {
    std::vector<int> nb, order, member;
    for (std::size_t i = b; i < e; ++i) fp[i] = feature_point(m, i, normal, area, centroid, p, nb, order, member);
  }, 256);
  // Resampled blends (f:blend) are no chamfers: no face touching one gets a feature point.
  OpenMesh::FPropHandleT<int> blend;
  if (m.get_property_handle(blend, kFaceBlend)) {
    std::vector<std::uint8_t> locked(m.n_vertices(), 0);
    for (auto f : m.faces())
      if (m.property(blend, f) > 0)
        for (auto v : m.fv_range(f)) locked[std::size_t(v.idx())] = 1;
    for (std::size_t i = 0; i < nf; ++i)
      for (auto v : m.fv_range(FaceHandle(static_cast<int>(i))))
        if (locked[std::size_t(v.idx())]) fp[i].rank = 0;
  }
  bool any = false;
  for (const FacePoint& f : fp) any |= f.rank > 0;
  if (!any) return 0;
  snapshot = m;
  fold_limit = std::max(max_dihedral(m), geom::deg_to_rad(135.0)) + 1e-9;
  // Corners: one snapped vertex per rank-3 point (grouped on a grid of 1e-6 · bbox diagonal).
  const double q = std::max(1e-6 * bbox_diagonal(m), 1e-300);
  std::map<std::array<long long, 3>, VertexHandle> corners;
  std::vector<std::uint8_t> corner_face(nf, 0);
  for (std::size_t i = 0; i < nf; ++i) {
    if (fp[i].rank != 3) continue;
    const std::array<long long, 3> key = {std::llround(fp[i].x[0] / q), std::llround(fp[i].x[1] / q),
                                          std::llround(fp[i].x[2] / q)};
    auto it = corners.find(key);
    if (it == corners.end()) {
      VertexHandle best;
      double best_d = INFINITY;
      for (auto v : m.fv_range(FaceHandle(static_cast<int>(i))))
        if (const double d = (m.point(v) - fp[i].x).sqrnorm(); d < best_d) best_d = d, best = v;
      m.set_point(best, fp[i].x);
      it = corners.emplace(key, best).first;
      corner_vertices.push_back(best);
      ++r.recovered_corners;
    }
    corner_face[i] = 1;
  }
  std::size_t moved = r.recovered_corners;
  // Line points: split the band faces (not touching a snapped corner).
  OpenMesh::FPropHandleT<int> region = region_property(m);
  std::vector<std::uint8_t> is_new;
  is_new.assign(m.n_vertices(), 0);
  for (const auto& [key, v] : corners) is_new[v.idx()] = 1;
  for (std::size_t i = 0; i < nf; ++i) {
    if (fp[i].rank != 2 || corner_face[i]) continue;
    const FaceHandle f(static_cast<int>(i));
    bool touches_corner = false;
    for (auto v : m.fv_range(f)) touches_corner |= is_new[v.idx()] != 0;
    if (touches_corner) continue;
    const int reg = m.property(region, f);
    const VertexHandle v = m.add_vertex(fp[i].x);
    m.split(f, v);
    for (auto g : m.vf_range(v)) m.property(region, g) = reg;
    is_new.resize(m.n_vertices(), 0);
    is_new[v.idx()] = 1;
    ++moved;
  }
  r.recovered_feature_vertices = moved;
  if (!moved) return 0;
  // Flips that lay edges along the recovered lines: passes until none lowers the outer jumps.
  OpenMesh::EPropHandleT<bool> feat;
  const bool has_feat = m.get_property_handle(feat, kEdgeFeature);
  for (int pass = 0; pass < 10; ++pass) {
    std::size_t flips = 0;
    for (auto e : m.edges()) {
      if (m.is_boundary(e) || !m.is_flip_ok(e)) continue;
      const auto [h, o, a, b, c, d] = edge_quad(m, e);
      if (!is_new[c.idx()] && !is_new[d.idx()]) continue;
      if (m.property(region, m.face_handle(h)) != m.property(region, m.face_handle(o))) continue;
      if (!quad_ok_after_flip(m, e)) continue;
      const double before = outer_jumps(m, e);
      m.flip(e);
      const double after = outer_jumps(m, e);
      if (after < before - 1e-3) {
        ++flips;
        if (has_feat) m.property(feat, e) = false;
      } else {
        m.flip(e);  // back
      }
    }
    r.recovery_flips += flips;
    if (!flips) break;
  }
  return moved;
}

}  // namespace

}  // namespace meshprep::remesh_detail
