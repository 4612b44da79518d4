// Feature points of Extended Marching Cubes (Kobbelt et al. 2001, §3.2): a loop whose crossing
// normals span a cone wider than the feature angle gets the point minimising the squared
// distances to the tangent planes at its crossings, from the truncated-SVD pseudo-inverse,
// solved relative to the mean crossing point (so a rank-deficient system picks the point of the
// feature nearest to the crossings' centre).
#include "pipeline/extract/emc/detail.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace meshprep::emc {

bool feature_point(const Settings& s, CellPatch& patch, int l) {
  const int n = patch.loop_size(l);
  const std::uint8_t* le = patch.loop_edge.data() + patch.loop_begin[l];
  int idx[12], m = 0;
  for (int q = 0; q < n; ++q)
    if (!patch.pt[le[q]].synthesized) idx[m++] = le[q];
  if (m < 2) return false;

  double min_dot = 2;
  int pa = 0, pb = 0;
  for (int x = 0; x < m; ++x)
    for (int y = x + 1; y < m; ++y) {
      const double dot = patch.pt[idx[x]].n | patch.pt[idx[y]].n;
      if (dot < min_dot) min_dot = dot, pa = idx[x], pb = idx[y];
    }
  if (!(min_dot < s.cos_feature)) return false;

  // Edge or corner (the paper's test): the direction normal to the two most different normals;
  // a normal leaving the plane normal to it by more than the corner angle makes a corner.
  Vec3 dir = patch.pt[pa].n % patch.pt[pb].n;
  bool corner = false;
  const double dlen = dir.norm();
  if (dlen > 1e-12) {
    dir /= dlen;
    for (int x = 0; x < m; ++x) corner |= std::abs(patch.pt[idx[x]].n | dir) > s.sin_corner;
  }

  Vec3 mean(0, 0, 0);
  for (int x = 0; x < m; ++x) mean += patch.pt[idx[x]].p;
  mean /= m;
  // Normal equations of the (at most 12) planes: M = A^T A is 3x3 with eigenvalues sigma^2 of A
  // (unit normals, so the truncation at 0.1 sigma_max keeps M well conditioned); the fixed-size
  // JacobiSVD of M gives V and sigma^2.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (int x = 0; x < m; ++x) {
    const EdgePoint& ep = patch.pt[idx[x]];
    const Eigen::Vector3d nn(ep.n[0], ep.n[1], ep.n[2]);
    M += nn * nn.transpose();
    atb += nn * (ep.n | (ep.p - mean));
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullV);
  const Eigen::Vector3d sv2 = svd.singularValues();
  const Eigen::Matrix3d V = svd.matrixV();
  const double smax = std::sqrt(std::max(0.0, sv2(0)));
  int rank = corner ? 3 : 2;
  while (rank > 0 && !(std::sqrt(std::max(0.0, sv2(rank - 1))) >= s.sv_threshold * smax && sv2(rank - 1) > 0)) --rank;
  if (rank < 2) return false;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int r = 0; r < rank; ++r) x += V.col(r) * (V.col(r).dot(atb) / sv2(r));
  Vec3 p = mean + Vec3(x(0), x(1), x(2));
  for (int a = 0; a < 3; ++a) p[a] = std::clamp(p[a], -s.clamp_margin, 1 + s.clamp_margin);
  // The fan must be a proper disk: no face of (near) zero area, none turned against the normals
  // at its two loop points (a point clamped onto a face segment, or far off the crossings'
  // planes); otherwise the loop keeps its plain triangulation.
  for (int q = 0; q < n; ++q) {
    const EdgePoint& e1 = patch.pt[le[q]];
    const EdgePoint& e2 = patch.pt[le[(q + 1) % n]];
    const Vec3 fn = (e1.p - p) % (e2.p - p);
    if (!(fn.norm() > 1e-3) || !((fn | (e1.n + e2.n)) > 0)) {
      ++patch.rejected_features;
      return false;
    }
  }
  patch.kind[l] = LoopKind::Feature;
  patch.rank[l] = static_cast<std::uint8_t>(rank);
  patch.extra[l] = p;
  return true;
}

}  // namespace meshprep::emc
