// Small double-precision triangle helpers shared by the reference surface, the BVH and the
// quality metrics. Closest point on a triangle: Ericson, Real-Time Collision Detection (2005)
// §5.1.5 (Voronoi-region test, no square roots). Angles use atan2(|u×v|, u·v), which stays
// accurate near 0° and 180° where acos(u·v) loses half the digits.
#pragma once

#include "pipeline/core/mesh.h"

#include <algorithm>
#include <cmath>

namespace meshprep::geom {

inline Vec3 triangle_normal_unnormalized(const Vec3& a, const Vec3& b, const Vec3& c) {
  return OpenMesh::cross(b - a, c - a);
}

// Unit normal; zero vector for a zero-area triangle.
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 n = triangle_normal_unnormalized(a, b, c);
  const double len = n.norm();
  return len > 0 ? n / len : Vec3(0, 0, 0);
}

inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * triangle_normal_unnormalized(a, b, c).norm();
}

// Angle between two vectors in radians, in [0, pi]; 0 if either is zero.
inline double angle_between(const Vec3& u, const Vec3& v) {
  return std::atan2(OpenMesh::cross(u, v).norm(), OpenMesh::dot(u, v));
}

inline double rad_to_deg(double r) { return r * (180.0 / M_PI); }
inline double deg_to_rad(double d) { return d * (M_PI / 180.0); }

// Closest point to p on segment ab; exactly a or b at the clamps (keeps corners and
// axis-aligned lines bit-exact), a for a zero-length segment.
inline Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  if (!(len2 > 0)) return a;
  const double t = std::clamp(OpenMesh::dot(p - a, ab) / len2, 0.0, 1.0);
  if (t == 0.0) return a;
  if (t == 1.0) return b;
  return a + t * ab;
}

// Closest point to p on triangle abc (Ericson §5.1.5). Works for degenerate triangles too
// (it then returns a point on the segment / the point).
inline Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? a + (d1 / den) * ab : a;
  }
  const Vec3 cp = p - c;
  const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? a + (d2 / den) * ac : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? b + ((d4 - d3) / den) * (c - b) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate triangle reaching here: fall back to the closest vertex
    const double da = (p - a).sqrnorm(), db = (p - b).sqrnorm(), dc = (p - c).sqrnorm();
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
  }
  const double denom = 1.0 / sum;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Interior angles (radians) at a, b, c.
struct TriangleAngles {
  double at_a, at_b, at_c;
  double min() const { return std::min({at_a, at_b, at_c}); }
  double max() const { return std::max({at_a, at_b, at_c}); }
};
inline TriangleAngles triangle_angles(const Vec3& a, const Vec3& b, const Vec3& c) {
  return {angle_between(b - a, c - a), angle_between(a - b, c - b), angle_between(a - c, b - c)};
}

// Longest edge / (2·sqrt(3)·inradius): 1 for an equilateral triangle, infinite for zero area.
inline double aspect_ratio(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  const double area = triangle_area(a, b, c);
  const double perimeter = la + lb + lc;
  if (!(area > 0)) return INFINITY;
  const double inradius = 2 * area / perimeter;
  return std::max({la, lb, lc}) / (2 * std::sqrt(3.0) * inradius);
}

// OpenFOAM's triangle quality (surfaceCheck's "equilateral=1, collapsed=0"): the area over that
// of the equilateral triangle in the same circumcircle, 3·sqrt(3)/4 · R² with R = abc / (4 area).
inline double openfoam_quality(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const double area = triangle_area(p0, p1, p2);
  const double abc = (p1 - p0).norm() * (p2 - p1).norm() * (p0 - p2).norm();
  const double R = area > 0 ? abc / (4 * area) : 0;
  return R > 0 ? area / (0.75 * std::sqrt(3.0) * R * R) : 0;
}

}  // namespace meshprep::geom
