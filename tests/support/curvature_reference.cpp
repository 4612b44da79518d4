#include "tests/support/curvature_reference.h"

#include <Eigen/Dense>

#include <cmath>
#include <set>

namespace meshprep::test {

PlainFit plain_paraboloid_fit(const Mesh& mesh, VertexHandle v, const Vec3& n) {
  std::set<int> ring;
  for (auto w : mesh.vv_range(v)) {
    ring.insert(w.idx());
    for (auto x : mesh.vv_range(w)) ring.insert(x.idx());
  }
  ring.erase(v.idx());
  PlainFit fit;
  const Vec3 e = std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  fit.t1 = OpenMesh::cross(n, e).normalized();
  fit.t2 = OpenMesh::cross(n, fit.t1);
  Eigen::MatrixXd a(static_cast<Eigen::Index>(ring.size()), 5);
  Eigen::VectorXd h(static_cast<Eigen::Index>(ring.size()));
  Eigen::Index row = 0;
  for (int w : ring) {
    const Vec3 d = mesh.point(VertexHandle(w)) - mesh.point(v);
    const double x = OpenMesh::dot(d, fit.t1), y = OpenMesh::dot(d, fit.t2);
    a.row(row) << x * x, x * y, y * y, x, y;
    h[row++] = -OpenMesh::dot(d, n);
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(h);
  fit.a = c[0], fit.b = c[1], fit.c = c[2];
  return fit;
}

}  // namespace meshprep::test
