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
#include "pipeline/decimate/detail.h"
#include "pipeline/quality/detail.h"

#include <algorithm>
#include <cmath>

namespace meshprep::decimate_detail {

namespace {

constexpr int kMaxGrid = 6;  // finest sample grid per face (28 samples)

// Is x within radius of the reference? A reference face believed near x (`hint`) is tried first:
// when it is close enough no search runs, and its distance (an upper bound of the true one, all
// a bound needs) is reported; else the search starts from it. A hint only saves time: any face
// index gives the same verdict (torus 1M at 1e-4 of the diagonal: 3/4 of the stage's time went
// to the point queries).
bool within(const State& s, const Vec3& x, double radius, double* distance, std::uint32_t hint) {
  const ReferenceSurface& ref = *s.reference;
  if (hint < ref.face_count()) {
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
  if (distance) *distance = cp.distance;
  return true;
}

// The hint for a point x of a new fan face: the face the input point nearest to x came from,
// among the points the backward check assigned to that fan face (`near`; none: no hint).
template <class Near>
bool face_within(const State& s, const std::array<Vec3, 3>& q, Near&& near) {
  const double E = s.max_error;
  double dmax = 0;
  for (const Vec3& x : q) {
    double d = 0;
    if (!within(s, x, E, &d, near(x))) return false;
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
      const Vec3 x = q[0] + a * (q[1] - q[0]) + b * (q[2] - q[0]);
      if (!within(s, x, radius, nullptr, near(x))) return false;
    }
  return true;
}

Vec3 point_position(const State& s, std::uint32_t pt) {
  const std::size_t n = s.original.size();
  if (pt < n) return s.original[pt];
  const std::size_t ns = s.sample_bary.size(), f = (pt - n) / ns;
  const auto& b = s.sample_bary[(pt - n) % ns];
  const std::uint32_t* t = &s.input_tri[3 * f];
  return b[0] * s.original[t[0]] + b[1] * s.original[t[1]] + b[2] * s.original[t[2]];
}

// An input face holding the point (its face for a sample).
std::uint32_t point_source(const State& s, std::uint32_t pt) {
  const std::size_t n = s.original.size();
  return pt < n ? s.vertex_source[pt] : static_cast<std::uint32_t>((pt - n) / s.sample_bary.size());
}

void collect(const State& s, Scratch& sc, std::uint32_t f) {
  for (std::uint32_t pt = s.face_head[f]; pt != kNone; pt = s.point_next[pt]) sc.points.push_back(pt);
}

}  // namespace

void init_error_bound(State& s) {
  const std::size_t n = s.pos.size(), nf = s.tri.size() / 3;
  s.sample_bary = quality_detail::sample_barycentrics(QualityParams{}.samples_per_face);
  const std::size_t ns = s.sample_bary.size();
  s.original = s.pos;
  s.input_tri = s.tri;
  s.holds_point.assign(n, 1);
  s.face_head.assign(nf, kNone);
  s.point_next.assign(n + ns * nf, kNone);
  s.vertex_source.assign(n, kNone);
  for (std::size_t f = 0; f < nf; ++f) {
    if (!s.face_alive[f]) continue;
    for (int k = 0; k < 3; ++k)
      if (s.vertex_source[s.tri[3 * f + k]] == kNone) s.vertex_source[s.tri[3 * f + k]] = std::uint32_t(f);
    for (std::size_t k = 0; k < ns; ++k) {
      const auto pt = static_cast<std::uint32_t>(n + ns * f + k);
      s.point_next[pt] = s.face_head[f];
      s.face_head[f] = pt;
    }
  }
  s.max_point_distance = 0;
}

Verdict check_error_bound(const State& s, Scratch& sc, const Candidate& c) {
  const std::uint32_t u = c.from, v = c.to;
  const bool to_moves = c.p != s.pos[v];
  // The new fan's geometry; which faces change.
  sc.fan_geom.clear();
  sc.fan_changed.clear();
  for (std::uint32_t f : sc.fan) {
    std::array<Vec3, 3> q;
    bool changed = false;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t w = s.tri[3 * f + k];
      changed |= w == u || (w == v && to_moves);
      q[k] = (w == u || w == v) ? c.p : s.pos[w];
    }
    sc.fan_geom.push_back(q);
    sc.fan_changed.push_back(changed);
  }
  // Reference → output: every point of the changed fans finds a new fan face within E.
  sc.points.clear();
  s.for_each_face(u, [&](std::uint32_t f) { collect(s, sc, f); });
  if (to_moves)  // faces on the edge were collected with from's fan already
    s.for_each_face(v, [&](std::uint32_t f) {
      if (s.tri[3 * f] != u && s.tri[3 * f + 1] != u && s.tri[3 * f + 2] != u) collect(s, sc, f);
    });
  if (s.holds_point[u]) sc.points.push_back(u);
  if (to_moves && s.holds_point[v]) sc.points.push_back(v);
  sc.point_slot.clear();
  sc.point_pos.clear();
  const double E2 = s.max_error * s.max_error;
  double worst2 = 0;
  for (std::uint32_t pt : sc.points) {
    const Vec3 x = point_position(s, pt);
    sc.point_pos.push_back(x);
    std::size_t found = sc.fan.size();
    double d2 = 0;
    for (std::size_t i = 0; i < sc.fan.size() && found == sc.fan.size(); ++i) {
      const auto& q = sc.fan_geom[i];
      d2 = (geom::closest_point_on_triangle(x, q[0], q[1], q[2]) - x).sqrnorm();
      if (d2 <= E2) found = i;
    }
    if (found == sc.fan.size()) return Verdict::Error;
    worst2 = std::max(worst2, d2);
    sc.point_slot.push_back(std::uint32_t(found));
  }
  sc.pending_point_distance = std::sqrt(worst2);
  // The points by fan face (a counting sort of their slots).
  sc.slot_begin.assign(sc.fan.size() + 1, 0);
  for (std::uint32_t slot : sc.point_slot) ++sc.slot_begin[slot + 1];
  for (std::size_t i = 0; i < sc.fan.size(); ++i) sc.slot_begin[i + 1] += sc.slot_begin[i];
  sc.slot_points.resize(sc.points.size());
  sc.slot_fill.assign(sc.slot_begin.begin(), sc.slot_begin.end() - 1);
  for (std::size_t k = 0; k < sc.points.size(); ++k) sc.slot_points[sc.slot_fill[sc.point_slot[k]]++] = std::uint32_t(k);
  // Output → reference: every changed fan face within E, each of its sample points first tried
  // against the source face of the nearest input point assigned to it.
  for (std::size_t i = 0; i < sc.fan.size(); ++i) {
    if (!sc.fan_changed[i]) continue;
    auto near = [&](const Vec3& x) {
      std::uint32_t hint = kNone;
      double best = INFINITY;
      for (std::uint32_t j = sc.slot_begin[i]; j < sc.slot_begin[i + 1]; ++j) {
        const std::uint32_t k = sc.slot_points[j];
        const double d2 = (sc.point_pos[k] - x).sqrnorm();
        if (d2 < best) best = d2, hint = point_source(s, sc.points[k]);
      }
      return hint;
    };
    if (!face_within(s, sc.fan_geom[i], near)) return Verdict::Error;
  }
  return Verdict::Ok;
}

void commit_error_bound(State& s, const Scratch& sc, const Candidate& c) {
  const bool to_moves = c.p != s.pos[c.to];
  s.for_each_face(c.from, [&](std::uint32_t f) { s.face_head[f] = kNone; });
  if (to_moves) s.for_each_face(c.to, [&](std::uint32_t f) { s.face_head[f] = kNone; });
  for (std::size_t i = 0; i < sc.points.size(); ++i) {
    const std::uint32_t pt = sc.points[i], f = sc.fan[sc.point_slot[i]];
    s.point_next[pt] = s.face_head[f];
    s.face_head[f] = pt;
  }
  s.holds_point[c.from] = 0;
  if (to_moves) s.holds_point[c.to] = 0;
}

}  // namespace meshprep::decimate_detail
