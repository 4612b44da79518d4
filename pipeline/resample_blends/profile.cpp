// Profile replacement (profile.h): the new profile of a rib from its fitted circle and rims, and
// the central projection onto planes rounded by a radius (closest points on a small convex
// polyhedron by its active faces).
#include "pipeline/resample_blends/profile.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace meshprep::blends {
namespace {

Vec3 rotate(const Vec3& v, const Vec3& t, double a) { return std::cos(a) * v + std::sin(a) * OpenMesh::cross(t, v); }

// The planes below are offset inwards by `offset`: n·x = d - offset (the eroded set of a radius).

// The point nearest y on {n·x = d - offset for the planes idx[0..count)}, false when they are
// dependent.
bool project_onto(const std::vector<Plane>& planes, double offset, const std::size_t* idx, std::size_t count, const Vec3& y, Vec3& out) {
  if (count == 1) {
    const Plane& p = planes[idx[0]];
    out = y - (OpenMesh::dot(p.n, y) - (p.d - offset)) * p.n;
    return true;
  }
  Eigen::MatrixXd A(static_cast<Eigen::Index>(count), 3);
  Eigen::VectorXd r(static_cast<Eigen::Index>(count));
  const Eigen::Vector3d ye(y[0], y[1], y[2]);
  for (std::size_t k = 0; k < count; ++k) {
    const Plane& p = planes[idx[k]];
    A.row(static_cast<Eigen::Index>(k)) << p.n[0], p.n[1], p.n[2];
    r(static_cast<Eigen::Index>(k)) = A.row(static_cast<Eigen::Index>(k)).dot(ye) - (p.d - offset);
  }
  const Eigen::MatrixXd G = A * A.transpose();
  if (!(std::abs(G.determinant()) > 1e-10)) return false;
  const Eigen::Vector3d x = ye - A.transpose() * G.ldlt().solve(r);
  out = Vec3(x(0), x(1), x(2));
  return true;
}

bool inside(const std::vector<Plane>& planes, double offset, const Vec3& y, double eps) {
  for (const Plane& p : planes)
    if (OpenMesh::dot(p.n, y) > p.d - offset + eps) return false;
  return true;
}

// Distance from y to the convex set {n·x <= d - offset}: the nearest feasible projection onto
// the intersection of one, two or three of its planes (the closest point lies on one such face).
double distance_to(const std::vector<Plane>& planes, double offset, const Vec3& y) {
  const double eps = 1e-9 * (1 + y.norm());
  if (inside(planes, offset, y, eps)) return 0;
  double best = INFINITY;
  const std::size_t n = planes.size();
  std::size_t idx[3];
  Vec3 x;
  auto consider = [&](std::size_t count) {
    if (project_onto(planes, offset, idx, count, y, x) && inside(planes, offset, x, eps)) best = std::min(best, (x - y).norm());
  };
  for (idx[0] = 0; idx[0] < n; ++idx[0]) {
    consider(1);
    for (idx[1] = idx[0] + 1; idx[1] < n; ++idx[1]) {
      consider(2);
      for (idx[2] = idx[1] + 1; idx[2] < n; ++idx[2]) consider(3);
    }
  }
  return best;
}

}  // namespace

ProfileMode profile_mode(const std::string& name) {
  if (name == "sharp") return ProfileMode::Sharp;
  if (name == "chamfer") return ProfileMode::Chamfer;
  if (name == "radius") return ProfileMode::Radius;
  return ProfileMode::Keep;
}

bool NewProfile::set(const RibGeometry& g, const ProfileTarget& target, std::string& why) {
  g_ = g;
  mode_ = target.mode;
  radius_ = target.radius;
  p0_ = g.centre + g.r0 * g.e0;
  p1_ = g.centre + g.r1 * g.e1;
  // The planes' normals on the centre's side: the faces' (outward · sign), else the circle's.
  const Vec3 m0 = g.n0.norm() > 0 ? g.sign * g.n0 : g.e0, m1 = g.n1.norm() > 0 ? g.sign * g.n1 : g.e1;
  plane0.n = m0;
  plane0.d = OpenMesh::dot(m0, p0_);
  plane1.n = m1;
  plane1.d = OpenMesh::dot(m1, p1_);
  // The tangent lines: each plane cut by the rib plane, heading towards the other rim.
  d0_ = OpenMesh::cross(m0, g.tangent);
  d1_ = OpenMesh::cross(m1, g.tangent);
  if (!(d0_.norm() > 1e-9 && d1_.norm() > 1e-9)) {
    why = "a neighbour runs across the spine";
    return false;
  }
  d0_.normalize();
  d1_.normalize();
  if (OpenMesh::dot(d0_, p1_ - p0_) < 0) d0_ = -d0_;
  if (OpenMesh::dot(d1_, p0_ - p1_) < 0) d1_ = -d1_;
  // The turn from neighbour 0 to neighbour 1 about the tangent, seen in the rib plane.
  u0_ = m0 - OpenMesh::dot(m0, g.tangent) * g.tangent;
  Vec3 u1 = m1 - OpenMesh::dot(m1, g.tangent) * g.tangent;
  u0_.normalize();
  u1.normalize();
  signed_turn_ = std::atan2(OpenMesh::dot(OpenMesh::cross(u0_, u1), g.tangent), OpenMesh::dot(u0_, u1));
  turn_ = std::abs(signed_turn_);
  constexpr double kDeg = std::numbers::pi / 180;
  if (turn_ < 2 * kDeg || turn_ > 170 * kDeg) {
    why = "its rims' tangent planes are nearly parallel (opening angle under 2 or over 170 degrees)";
    return false;
  }
  // p0 + l d0 = p1 + m d1 in the rib plane.
  const Vec3 w = p1_ - p0_;
  const double c01 = OpenMesh::dot(d0_, d1_), det = 1 - c01 * c01;
  const double l = (OpenMesh::dot(d0_, w) - c01 * OpenMesh::dot(d1_, w)) / det, m = l * c01 - OpenMesh::dot(d1_, w);
  if (!(l > 0 && m > 0)) {
    why = "its rims' tangent lines do not meet ahead of both rims";
    return false;
  }
  corner = p0_ + l * d0_;
  len_[0] = len_[1] = len_[2] = 0;
  switch (mode_) {
    case ProfileMode::Keep:
    case ProfileMode::Sharp:
      len_[0] = l;
      len_[2] = m;
      break;
    case ProfileMode::Chamfer: {
      len_[0] = w.norm();
      Vec3 n = OpenMesh::cross(w, g.tangent);
      n.normalize();
      if (OpenMesh::dot(n, m0 + m1) < 0) n = -n;
      chamfer.n = n;
      chamfer.d = OpenMesh::dot(n, p0_);
      break;
    }
    case ProfileMode::Radius: {
      const double tau = radius_ * std::tan(0.5 * turn_);
      if (tau > l || tau > m) {
        why = "the new radius does not fit between its rims (larger than the fillet's own)";
        return false;
      }
      q0_ = p0_ + (l - tau) * d0_;
      q1_ = p1_ + (m - tau) * d1_;
      arc_centre_ = q0_ - radius_ * u0_;
      len_[0] = l - tau;
      len_[1] = radius_ * turn_;
      len_[2] = m - tau;
      break;
    }
  }
  return true;
}

Vec3 NewProfile::point(int part, double w, Vec3& normal) const {
  switch (mode_) {
    case ProfileMode::Chamfer:
      normal = g_.sign * chamfer.n;
      return p0_ + w * (p1_ - p0_);
    case ProfileMode::Radius:
      if (part == 0) {
        normal = g_.sign * plane0.n;
        return p0_ + w * (q0_ - p0_);
      }
      if (part == 1) {
        const Vec3 d = rotate(u0_, g_.tangent, w * signed_turn_);
        normal = g_.sign * d;
        return arc_centre_ + radius_ * d;
      }
      normal = g_.sign * plane1.n;
      return q1_ + w * (p1_ - q1_);
    default:
      if (part == 0) {
        normal = g_.sign * plane0.n;
        return p0_ + w * (corner - p0_);
      }
      normal = g_.sign * plane1.n;
      return corner + w * (p1_ - corner);
  }
}

Vec3 profile_sample(const NewProfile& p, const ProfileCounts& counts, std::size_t i, Vec3& normal) {
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t nk = counts.part[k];
    if (nk == 0) continue;
    if (i <= start + nk) {
      const Vec3 x = p.point(k, static_cast<double>(i - start) / static_cast<double>(nk), normal);
      if (i == start + nk)  // a crease (Sharp) or a tangent joint: the next part's normal averages in
        for (int k2 = k + 1; k2 < 3; ++k2)
          if (counts.part[k2] > 0) {
            Vec3 n2;
            p.point(k2, 0, n2);
            const Vec3 sum = normal + n2;
            if (sum.norm() > 0) normal = sum.normalized();
            break;
          }
      return x;
    }
    start += nk;
  }
  return p.point(2, 1, normal);
}

Vec3 central_projection(const Vec3& from, const Vec3& x, const std::vector<Plane>& planes, double radius) {
  Vec3 u = x - from;
  const double len = u.norm();
  if (!(len > 0)) return x;
  u /= len;
  double t_exit = INFINITY;
  for (const Plane& p : planes) {
    const double nu = OpenMesh::dot(p.n, u);
    if (nu > 1e-12) t_exit = std::min(t_exit, (p.d - OpenMesh::dot(p.n, from)) / nu);
  }
  if (!(t_exit < INFINITY) || t_exit < 0) return x;
  if (radius <= 0) return from + t_exit * u;
  // dist(from + t u, planes eroded by radius) - radius rises from < 0 at t = 0 to >= 0 where the
  // ray leaves the planes.
  double lo = 0, hi = t_exit;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (distance_to(planes, radius, from + mid * u) < radius ? lo : hi) = mid;
  }
  return from + (0.5 * (lo + hi)) * u;
}

bool planes_point(const std::vector<Plane>& planes, double offset, Vec3& out) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Plane& p : planes) {
    const Eigen::Vector3d n(p.n[0], p.n[1], p.n[2]);
    M += n * n.transpose();
    b += n * (p.d - offset);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  if (!(es.eigenvalues()(0) > 0.05 * es.eigenvalues()(2))) return false;
  const Eigen::Vector3d x = M.ldlt().solve(b);
  out = Vec3(x(0), x(1), x(2));
  return true;
}

std::vector<Plane> distinct_planes(const std::vector<Plane>& planes, double tol) {
  const double min_cos = std::cos(std::numbers::pi / 180);
  std::vector<Plane> out;
  std::vector<int> count;
  for (const Plane& p : planes) {
    std::size_t k = 0;
    for (; k < out.size(); ++k)
      if (OpenMesh::dot(out[k].n / count[k], p.n) > min_cos && std::abs(out[k].d / count[k] - p.d) < tol) break;
    if (k == out.size()) {
      out.push_back(p);
      count.push_back(1);
    } else {
      out[k].n += p.n;
      out[k].d += p.d;
      ++count[k];
    }
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double len = out[k].n.norm();
    out[k].n /= len;
    out[k].d /= len;
  }
  return out;
}

}  // namespace meshprep::blends
