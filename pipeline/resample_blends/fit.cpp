// Linear least-squares circle fit of a rib from points and normals (see fit.h; Botsch & Kobbelt
// 2001a, Kobbelt & Botsch 2003 §4). In the rib plane's basis (u, v) every point gives two rows
// a + r n_u = p_u, b + r n_v = p_v in the unknowns (a, b, r): a 3x3 normal-equation solve.
#include "pipeline/resample_blends/fit.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"

#include <Eigen/Dense>

#include <cmath>

namespace meshprep::blends {

void plane_basis(const Vec3& t, Vec3& u, Vec3& v) {
  const Vec3 a = std::abs(t[0]) < 0.6 ? Vec3(1, 0, 0) : (std::abs(t[1]) < 0.6 ? Vec3(0, 1, 0) : Vec3(0, 0, 1));
  u = OpenMesh::cross(t, a).normalized();
  v = OpenMesh::cross(t, u);
}

CircleFit fit_rib_circle(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const int* idx,
                         std::size_t count, const Vec3& origin, const Vec3& tangent) {
  CircleFit fit;
  if (count < 3) return fit;
  Vec3 u, v;
  plane_basis(tangent, u, v);
  // Normal equations of rows [1 0 nu | pu] and [0 1 nv | pv].
  double snu = 0, snv = 0, snn = 0, spu = 0, spv = 0, snp = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3 d = points[static_cast<std::size_t>(idx[k])] - origin;
    const Vec3& n = normals[static_cast<std::size_t>(idx[k])];
    const double nu = OpenMesh::dot(n, u), nv = OpenMesh::dot(n, v), pu = OpenMesh::dot(d, u), pv = OpenMesh::dot(d, v);
    snu += nu, snv += nv, snn += nu * nu + nv * nv, spu += pu, spv += pv, snp += nu * pu + nv * pv;
  }
  const double m = static_cast<double>(count);
  Eigen::Matrix3d a;
  a << m, 0, snu, 0, m, snv, snu, snv, snn;
  const Eigen::Vector3d b(spu, spv, snp);
  // Flat rib: the normals' in-plane parts are all equal, the r column is a multiple of the others.
  const double det = snn * m - snu * snu - snv * snv;
  if (!(det > 1e-12 * m * m)) return fit;
  const Eigen::Vector3d x = a.ldlt().solve(b);
  fit.centre = origin + x[0] * u + x[1] * v;
  fit.radius = x[2];
  double sq = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3 d = points[static_cast<std::size_t>(idx[k])] - origin;
    const Vec3& n = normals[static_cast<std::size_t>(idx[k])];
    const double eu = x[0] + x[2] * OpenMesh::dot(n, u) - OpenMesh::dot(d, u);
    const double ev = x[1] + x[2] * OpenMesh::dot(n, v) - OpenMesh::dot(d, v);
    sq += eu * eu + ev * ev;
  }
  fit.rms = std::sqrt(sq / m);
  fit.ok = std::isfinite(fit.radius) && fit.radius != 0;
  return fit;
}

std::vector<Vec3> angle_weighted_normals(const Mesh& mesh) {
  std::vector<Vec3> normals(mesh.n_vertices(), Vec3(0, 0, 0));
  parallel_for_each_index(mesh.n_vertices(), [&](std::size_t i) {
    const VertexHandle vh(static_cast<int>(i));
    if (mesh.status(vh).deleted()) return;
    Vec3 sum(0, 0, 0);
    const Vec3 p = mesh.point(vh);
    for (auto h : mesh.voh_range(vh)) {
      if (mesh.is_boundary(h)) continue;
      const Vec3 a = mesh.point(mesh.to_vertex_handle(h));
      const Vec3 b = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
      const Vec3 n = geom::triangle_normal(p, a, b);
      sum += geom::angle_between(a - p, b - p) * n;
    }
    const double len = sum.norm();
    normals[i] = len > 0 ? sum / len : sum;
  });
  return normals;
}

}  // namespace meshprep::blends
