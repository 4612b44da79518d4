// Quadric error metrics (Garland & Heckbert, SIGGRAPH 1997) with area-weighted face planes and
// feature-preserving constraint planes (Kobbelt, Campagna, Seidel 1998; Garland & Heckbert's
// boundary planes): along every feature or boundary edge, the plane through the edge
// perpendicular to each adjacent face penalises sliding off the feature. The kept position is
// the quadric minimiser only between two smooth vertices; feature vertices keep an endpoint.
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/decimate/detail.h"

#include <cmath>

namespace meshprep::decimate_detail {

void Quadric::add_plane(const Vec3& n, double d, double weight) {
  a00 += weight * n[0] * n[0];
  a01 += weight * n[0] * n[1];
  a02 += weight * n[0] * n[2];
  a11 += weight * n[1] * n[1];
  a12 += weight * n[1] * n[2];
  a22 += weight * n[2] * n[2];
  b0 += weight * d * n[0];
  b1 += weight * d * n[1];
  b2 += weight * d * n[2];
  c += weight * d * d;
  w += weight;
}

Quadric& Quadric::operator+=(const Quadric& q) {
  a00 += q.a00, a01 += q.a01, a02 += q.a02, a11 += q.a11, a12 += q.a12, a22 += q.a22;
  b0 += q.b0, b1 += q.b1, b2 += q.b2, c += q.c, w += q.w;
  return *this;
}

double Quadric::eval(const Vec3& p) const {
  const double x = p[0], y = p[1], z = p[2];
  return x * (a00 * x + 2 * (a01 * y + a02 * z + b0)) + y * (a11 * y + 2 * (a12 * z + b1)) +
         z * (a22 * z + 2 * b2) + c;
}

bool Quadric::minimizer(Vec3& out) const {
  // Solve A p = -b by Cramer's rule; refuse when det is tiny against the scale of A (a flat or
  // cylindrical neighbourhood has a singular A and no unique minimiser).
  const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
  const double det = a00 * c00 + a01 * c01 + a02 * c02;
  const double scale = a00 + a11 + a22;
  if (!(scale > 0) || std::abs(det) <= 1e-9 * scale * scale * scale) return false;
  const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
  const double inv = -1.0 / det;
  out = Vec3(inv * (c00 * b0 + c01 * b1 + c02 * b2), inv * (c01 * b0 + c11 * b1 + c12 * b2),
             inv * (c02 * b0 + c12 * b1 + c22 * b2));
  return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
}

void init_quadrics(State& s) {
  const double wf = s.params->feature_plane_weight;
  reserve_huge(s.quadric, s.pos.size());
  s.quadric.assign(s.pos.size(), Quadric{});
  parallel_for_each_index(s.pos.size(), [&](std::size_t vi) {
    const auto v = static_cast<std::uint32_t>(vi);
    Quadric q;
    for (std::uint32_t i = s.adj_offset[v]; i < s.adj_offset[v + 1]; ++i) {
      const std::uint32_t f = s.adj_faces[i];
      const std::uint32_t* t = &s.tri[3 * f];
      const Vec3 &p0 = s.pos[t[0]], &p1 = s.pos[t[1]], &p2 = s.pos[t[2]];
      Vec3 n = geom::triangle_normal_unnormalized(p0, p1, p2);
      const double twice_area = n.norm();
      if (!(twice_area > 0)) continue;
      n /= twice_area;
      q.add_plane(n, -OpenMesh::dot(n, p0), 0.5 * twice_area);
      if (!(wf > 0) || s.vclass[v] == std::uint8_t(VertexClass::Smooth)) continue;
      for (int k = 0; k < 3; ++k) {  // constraint planes of the face's feature edges at v
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        if ((a != v && b != v) || !s.features.contains(a, b)) continue;
        const Vec3 e = s.pos[b] - s.pos[a];
        const double len2 = e.sqrnorm();
        Vec3 m = OpenMesh::cross(e, n);
        const double mlen = m.norm();
        if (!(mlen > 0)) continue;
        m /= mlen;
        q.add_plane(m, -OpenMesh::dot(m, s.pos[a]), wf * len2);
      }
    }
    s.quadric[v] = q;
  });
}

namespace {

bool is_smooth(const State& s, std::uint32_t v) { return s.vclass[v] == std::uint8_t(VertexClass::Smooth); }
bool is_movable_feature(const State& s, std::uint32_t v) {
  return s.vclass[v] == std::uint8_t(VertexClass::Line) || s.vclass[v] == std::uint8_t(VertexClass::LineEnd);
}

Candidate make(std::uint32_t from, std::uint32_t to, const Vec3& p, const Quadric& q) {
  Candidate c;
  c.from = from;
  c.to = to;
  c.p = p;
  c.error = std::max(0.0, q.eval(p));
  return c;
}

// Both smooth: the minimiser when it is well defined and stays near the edge, else the best of
// the midpoint and the endpoints. The kept vertex is the endpoint whose position wins, if any.
Candidate plan_smooth(const State& s, std::uint32_t a, std::uint32_t b, const Quadric& q) {
  const Vec3 &pa = s.pos[a], &pb = s.pos[b];
  const Vec3 mid = 0.5 * (pa + pb);
  Candidate best = make(a, b, mid, q);
  Vec3 opt;
  if (q.minimizer(opt) && (opt - mid).sqrnorm() <= (pb - pa).sqrnorm()) {
    const Candidate c = make(a, b, opt, q);
    if (c.error < best.error) best = c;
  }
  const Candidate ca = make(b, a, pa, q), cb = make(a, b, pb, q);
  if (ca.error < best.error) best = ca;
  if (cb.error < best.error) best = cb;
  return best;
}

}  // namespace

Candidate plan_collapse(const State& s, std::uint32_t a, std::uint32_t b) {
  Quadric q = s.quadric[a];
  q += s.quadric[b];
  const bool sa = is_smooth(s, a), sb = is_smooth(s, b);
  if (sa && sb) return plan_smooth(s, a, b, q);
  if (sa) return make(a, b, s.pos[b], q);  // a smooth vertex joins the feature vertex
  if (sb) return make(b, a, s.pos[a], q);
  // Two feature vertices: only along a feature edge of their line, never a corner moving. A line
  // end may move along its one edge (the line shortens; a spurious one-edge line of a curved
  // tessellation vanishes instead of pinning two vertices for good).
  const bool ma = is_movable_feature(s, a), mb = is_movable_feature(s, b);
  const bool along_line = !s.params->lock_features && (ma || mb) && s.features.contains(a, b);
  if (!along_line) {
    Candidate c = make(a, b, s.pos[b], q);
    c.feature_refused = true;
    return c;
  }
  if (ma && mb) {
    const Candidate ca = make(b, a, s.pos[a], q), cb = make(a, b, s.pos[b], q);
    return ca.error < cb.error ? ca : cb;
  }
  return ma ? make(a, b, s.pos[b], q) : make(b, a, s.pos[a], q);
}

}  // namespace meshprep::decimate_detail
