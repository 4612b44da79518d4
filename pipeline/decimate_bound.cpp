// The enforced distance bound of the decimate stage, in both directions.
// Output → reference: the distance to a surface is 1-Lipschitz, so a face whose sample grid of
// spacing L/k (L its longest edge) lies within E − L/(k√3) of the reference lies within E
// everywhere (every point of a triangle is within L/√3 of one of its corners). That certificate
// is used when k <= 6 suffices; a face too large against its slack must instead have all 28
// samples of the k = 6 grid within E (denser than the quality report's 7 per face), which bounds
// the distance at the samples, not between them.
// Reference → output: every input vertex, and every sample the quality report takes on an input
// face (its 7 interior points), is a point assigned to the output face it is close to (as
// OpenMesh's ModHausdorffT and Cohen et al.'s simplification envelopes keep the vertices); a
// collapse is legal only if every point of the changed fans finds a new fan face within E. With
// the vertices alone, the large faces of CAD exports went over the bound inside (rocker-arm at
// E = 1e-3 of the diagonal: 1.2e-3 by the report; the thin-walled abc8 lid at 6e-3: 1.02e-2).
#include "pipeline/core/geometry.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/decimate_detail.h"
#include "pipeline/quality_detail.h"

#include <algorithm>
#include <cmath>

namespace meshprep::decimate_detail {

namespace {

constexpr int kMaxGrid = 6;  // finest sample grid per face (28 samples)

// Is x within radius of the reference? The reference face of the last hit (`hint`) is tried
// first: when it is close enough no search runs, and its distance (an upper bound of the true
// one, all a bound needs) is reported; else the search starts from it. Neighbouring samples of a
// fan mostly share their nearest reference face, so most samples cost one point-triangle test
// instead of a point query (torus 1M at 1e-4 of the diagonal: 3/4 of the stage's time went to
// the queries).
bool within(const State& s, const Vec3& x, double radius, double* distance, std::uint32_t& hint) {
  const ReferenceSurface& ref = *s.reference;
  if (hint != kNone) {
    const std::uint32_t* t = &ref.triangles()[3 * std::size_t(hint)];
    const double d = (geom::closest_point_on_triangle(x, ref.vertex(t[0]), ref.vertex(t[1]), ref.vertex(t[2])) - x).norm();
    if (d <= radius) {
      if (distance) *distance = d;
      return true;
    }
  }
  ReferenceSurface::QueryOptions o;
  o.max_distance = radius;
  o.hint_face = hint;
  const ClosestPoint cp = ref.closest_point(x, o);
  if (!cp.found || cp.distance > radius) return false;
  hint = cp.face;
  if (distance) *distance = cp.distance;
  return true;
}

bool face_within(const State& s, const std::array<Vec3, 3>& q, std::uint32_t& hint) {
  const double E = s.max_error;
  double dmax = 0;
  for (const Vec3& x : q) {
    double d = 0;
    if (!within(s, x, E, &d, hint)) return false;
    dmax = std::max(dmax, d);
  }
  const double L = std::sqrt(std::max({(q[1] - q[0]).sqrnorm(), (q[2] - q[1]).sqrnorm(), (q[0] - q[2]).sqrnorm()}));
  const double cover1 = L / std::sqrt(3.0);
  if (dmax + cover1 <= E) return true;
  // Lipschitz cover where a grid of at most kMaxGrid suffices; beyond that the samples of the
  // finest grid must lie within E themselves.
  const double slack = E - dmax;
  const double needed = slack > 0 ? std::ceil(cover1 / (0.5 * slack)) : INFINITY;
  const int k = needed <= kMaxGrid ? std::max(2, static_cast<int>(needed)) : kMaxGrid;
  const double radius = needed <= kMaxGrid ? E - cover1 / k : E;
  for (int i = 0; i <= k; ++i)
    for (int j = 0; i + j <= k; ++j) {
      if ((i == 0 && j == 0) || (i == k) || (j == k)) continue;  // corners were checked
      const double a = double(i) / k, b = double(j) / k;
      if (!within(s, q[0] + a * (q[1] - q[0]) + b * (q[2] - q[0]), radius, nullptr, hint)) return false;
    }
  return true;
}

void collect(const State& s, Scratch& sc, std::uint32_t f) {
  for (std::uint32_t pt = s.face_head[f]; pt != kNone; pt = s.point_next[pt]) sc.points.push_back(pt);
}

}  // namespace

void init_error_bound(State& s) {
  const std::size_t n = s.pos.size(), nf = s.tri.size() / 3;
  const std::vector<std::array<double, 3>> bary = quality_detail::sample_barycentrics(QualityParams{}.samples_per_face);
  s.original.clear();
  s.original.reserve(n + bary.size() * nf);
  s.original.assign(s.pos.begin(), s.pos.end());
  s.holds_point.assign(n, 1);  // points [0, n) are the vertices, the samples follow
  s.face_head.assign(nf, kNone);
  s.point_next.assign(n, kNone);
  for (std::size_t f = 0; f < nf; ++f) {
    if (!s.face_alive[f]) continue;
    const Vec3 &p0 = s.pos[s.tri[3 * f]], &p1 = s.pos[s.tri[3 * f + 1]], &p2 = s.pos[s.tri[3 * f + 2]];
    for (const auto& b : bary) {
      s.point_next.push_back(s.face_head[f]);
      s.face_head[f] = static_cast<std::uint32_t>(s.original.size());
      s.original.push_back(b[0] * p0 + b[1] * p1 + b[2] * p2);
    }
  }
  s.max_point_distance = 0;
}

Verdict check_error_bound(const State& s, Scratch& sc, const Candidate& c) {
  const std::uint32_t u = c.from, v = c.to;
  const bool to_moves = c.p != s.pos[v];
  sc.fan_geom.clear();
  std::uint32_t hint = kNone;  // reference face of the last hit
  for (std::uint32_t f : sc.fan) {
    std::array<Vec3, 3> q;
    bool changed = false;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t w = s.tri[3 * f + k];
      changed |= w == u || (w == v && to_moves);
      q[k] = (w == u || w == v) ? c.p : s.pos[w];
    }
    if (changed && !face_within(s, q, hint)) return Verdict::Error;
    sc.fan_geom.push_back(q);
  }
  sc.points.clear();
  s.for_each_face(u, [&](std::uint32_t f) { collect(s, sc, f); });
  if (to_moves)  // faces on the edge were collected with from's fan already
    s.for_each_face(v, [&](std::uint32_t f) {
      if (s.tri[3 * f] != u && s.tri[3 * f + 1] != u && s.tri[3 * f + 2] != u) collect(s, sc, f);
    });
  if (s.holds_point[u]) sc.points.push_back(u);
  if (to_moves && s.holds_point[v]) sc.points.push_back(v);
  sc.point_face.clear();
  const double E2 = s.max_error * s.max_error;
  double worst2 = 0;
  for (std::uint32_t pt : sc.points) {
    const Vec3& x = s.original[pt];
    std::uint32_t found = kNone;
    double d2 = 0;
    for (std::size_t i = 0; i < sc.fan.size() && found == kNone; ++i) {
      const auto& q = sc.fan_geom[i];
      d2 = (geom::closest_point_on_triangle(x, q[0], q[1], q[2]) - x).sqrnorm();
      if (d2 <= E2) found = sc.fan[i];
    }
    if (found == kNone) return Verdict::Error;
    worst2 = std::max(worst2, d2);
    sc.point_face.push_back(found);
  }
  sc.pending_point_distance = std::sqrt(worst2);
  return Verdict::Ok;
}

void commit_error_bound(State& s, const Scratch& sc, const Candidate& c) {
  const bool to_moves = c.p != s.pos[c.to];
  s.for_each_face(c.from, [&](std::uint32_t f) { s.face_head[f] = kNone; });
  if (to_moves) s.for_each_face(c.to, [&](std::uint32_t f) { s.face_head[f] = kNone; });
  for (std::size_t i = 0; i < sc.points.size(); ++i) {
    const std::uint32_t pt = sc.points[i], f = sc.point_face[i];
    s.point_next[pt] = s.face_head[f];
    s.face_head[f] = pt;
  }
  s.holds_point[c.from] = 0;
  if (to_moves) s.holds_point[c.to] = 0;
}

}  // namespace meshprep::decimate_detail
