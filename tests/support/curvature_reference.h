// The plain curvature fit, for tests and the features bench to compare against: at vertex v, the
// 2-ring as a std::set by circulators, the tangent frame of a given unit normal n, and a dense
// least-squares solve (Eigen QR) of the osculating paraboloid h = a x² + b xy + c y² + d x + e y.
#pragma once

#include "pipeline/core/mesh.h"

namespace meshprep::test {

struct PlainFit {
  double a = 0, b = 0, c = 0;  // the shape operator is [[2a, b], [b, 2c]] in (t1, t2)
  Vec3 t1{0, 0, 0}, t2{0, 0, 0};
};
PlainFit plain_paraboloid_fit(const Mesh& mesh, VertexHandle v, const Vec3& n);

}  // namespace meshprep::test
