// Local-walk projection of the remesh stage: the closest point on the reference found by walking
// from the reference face a vertex projected to last time over the faces around that face's
// corners, downhill in distance, to a local minimum; equal-distance faces are resolved by the
// preferred normal as ReferenceSurface::closest_point does. The walk's answer seeds an Embree
// query (ReferenceWalk::closest_point) whose sphere is then tiny, or, when the walk ends far
// inside its face neighbourhood (walk_only), is taken as it is.
#include "pipeline/core/geometry.h"
#include "pipeline/core/vertex_faces.h"
#include "pipeline/remesh/detail.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshprep::remesh_detail {

void ReferenceWalk::build(const ReferenceSurface& r) {
  ref = &r;
  const std::size_t nv = r.vertex_count(), nf = r.face_count();
  const std::vector<std::uint32_t>& tri = r.triangles();
  build_vertex_faces(tri.data(), nf, nv, first, faces);
  // The smallest altitude of each face: a point closer to a face than a share of it cannot be
  // closer to a face that shares no corner with it unless the surface comes back within that
  // distance (the certificate of walk_only).
  min_altitude.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Vec3 a = r.vertex(tri[3 * f]), b = r.vertex(tri[3 * f + 1]), c = r.vertex(tri[3 * f + 2]);
    const double twice_area = OpenMesh::cross(b - a, c - a).norm();
    const double longest = std::sqrt(std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()}));
    min_altitude[f] = longest > 0 ? twice_area / longest : 0.0;
  }
}

ReferenceWalk::Walk ReferenceWalk::walk(const Vec3& p, std::uint32_t start, const Vec3* preferred) const {
  Walk w;
  const std::vector<std::uint32_t>& tri = ref->triangles();
  const double tie = preferred ? ref->tie_tolerance() : 0.0;
  auto distance2 = [&](std::uint32_t f, Vec3& q) {
    q = geom::closest_point_on_triangle(p, ref->vertex(tri[3 * f]), ref->vertex(tri[3 * f + 1]), ref->vertex(tri[3 * f + 2]));
    return (p - q).sqrnorm();
  };
  // Whether q (on face f, at distance d from p) lies deeper inside f than 4 d from its edges: a
  // face touching f only along its boundary then has no point within d of p unless the surface
  // folds back onto f, and the neighbours need no test.
  auto deep_inside = [&](std::uint32_t f, const Vec3& q, double d) {
    const std::uint32_t* t = &tri[3 * f];
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = ref->vertex(t[k]), e = ref->vertex(t[(k + 1) % 3]) - a;
      const double el2 = e.sqrnorm();
      const double h = OpenMesh::cross(e, q - a).sqrnorm();
      if (!(h > 16.0 * d * d * el2)) return false;
    }
    return true;
  };
  std::uint32_t best = start;
  Vec3 best_q;
  double best_d = std::sqrt(distance2(start, best_q));
  for (int step = 0; step < kMaxSteps; ++step) {
    if (deep_inside(best, best_q, best_d + tie)) {
      w.converged = true;
      break;
    }
    std::uint32_t next = best;
    Vec3 next_q = best_q;
    double next_d = best_d;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t c = tri[3 * best + k];
      for (std::uint32_t j = first[c]; j < first[c + 1]; ++j) {
        const std::uint32_t f = faces[j];
        if (f == best) continue;
        // Each neighbour once: skip the faces around c that also hold an earlier corner.
        bool seen = false;
        for (int l = 0; l < k; ++l) {
          const std::uint32_t cl = tri[3 * best + l];
          seen |= tri[3 * f] == cl || tri[3 * f + 1] == cl || tri[3 * f + 2] == cl;
        }
        if (seen) continue;
        // Plane distance: a lower bound, rejects most neighbours without the region test.
        const double plane = std::abs(OpenMesh::dot(ref->face_normal(f), p - ref->vertex(tri[3 * f])));
        if (plane > next_d + tie) continue;
        Vec3 q;
        const double d = std::sqrt(distance2(f, q));
        bool take = d < next_d - tie;
        if (!take && preferred && d <= next_d + tie)
          take = OpenMesh::dot(ref->face_normal(f), *preferred) > OpenMesh::dot(ref->face_normal(next), *preferred);
        if (take) next = f, next_q = q, next_d = d;
      }
    }
    if (next == best) {
      w.converged = true;
      break;
    }
    // Strictly downhill, or a tie won by the normal (which cannot cycle: the normal's score rises).
    best = next, best_q = next_q, best_d = next_d;
  }
  w.cp.found = true;
  w.cp.face = best;
  w.cp.point = best_q;
  w.cp.distance = best_d;
  w.cp.normal = ref->face_normal(best);
  return w;
}

ClosestPoint ReferenceWalk::closest_point(const Vec3& p, std::uint32_t hint, const Vec3* preferred) const {
  ReferenceSurface::QueryOptions o;
  o.preferred_normal = preferred;
  if (hint >= ref->face_count()) return ref->closest_point(p, o);
  const Walk w = walk(p, hint, preferred);
  if (walk_only && w.converged && w.cp.distance <= kCertificate * min_altitude[w.cp.face]) return w.cp;
  o.hint_face = w.cp.face;
  return ref->closest_point(p, o);
}

ClosestPoint ReferenceWalk::closest_point_facing(const Vec3& p, std::uint32_t hint, const Vec3& normal, double min_dot) const {
  const ClosestPoint cp = closest_point(p, hint, &normal);
  if (!cp.found || OpenMesh::dot(cp.normal, normal) >= min_dot) return cp;
  ReferenceSurface::QueryOptions o;
  o.preferred_normal = &normal;
  o.min_normal_dot = min_dot;
  return ref->closest_point(p, o);
}

}  // namespace meshprep::remesh_detail
