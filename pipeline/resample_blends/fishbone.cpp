// The fishbone of one blend (fishbone.h): the blend's boundary arranged into rims and ends, the
// rib spacing and profile segments, then the grid and its zig-zag stitches.
#include "pipeline/resample_blends/fishbone.h"

#include "pipeline/resample_blends/fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace meshprep::blends {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

double mean_param(const Spine& spine, const std::vector<int>& chain, const std::vector<Vec3>& pos) {
  double s = 0;
  for (int v : chain) s += spine.param(pos[static_cast<std::size_t>(v)]);
  return chain.empty() ? 0 : s / static_cast<double>(chain.size());
}

// Whether a loop's edges run along the spine's tangent (summed), to orient closed rims.
bool runs_forward(const Spine& spine, const std::vector<int>& loop, const std::vector<Vec3>& pos) {
  double sum = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec3& p = pos[static_cast<std::size_t>(loop[i])];
    const Vec3& q = pos[static_cast<std::size_t>(loop[(i + 1) % loop.size()])];
    Vec3 c, t;
    double r;
    spine.at(spine.param(0.5 * (p + q)), c, t, r);
    sum += OpenMesh::dot(q - p, t);
  }
  return sum >= 0;
}

// The cyclic run of `loop` from index i to index j inclusive.
std::vector<int> cyclic_run(const std::vector<int>& loop, std::size_t i, std::size_t j) {
  std::vector<int> out;
  for (std::size_t k = i;; k = (k + 1) % loop.size()) {
    out.push_back(loop[k]);
    if (k == j || out.size() > loop.size()) break;
  }
  return out;
}

// The point where the plane (c, t) crosses the polyline (a loop when `closed`) nearest to c.
bool cross_plane(const std::vector<int>& chain, bool closed, const std::vector<Vec3>& pos, const Vec3& c, const Vec3& t,
                 Vec3& out) {
  double best = INFINITY;
  const std::size_t n = chain.size(), segs = closed ? n : n - 1;
  if (n == 1) {
    out = pos[static_cast<std::size_t>(chain[0])];
    return true;
  }
  for (std::size_t i = 0; i < segs; ++i) {
    const Vec3& p = pos[static_cast<std::size_t>(chain[i])];
    const Vec3& q = pos[static_cast<std::size_t>(chain[(i + 1) % n])];
    const double dp = OpenMesh::dot(p - c, t), dq = OpenMesh::dot(q - c, t);
    if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || dp == dq) continue;
    const Vec3 x = p + (q - p) * (dp / (dp - dq));
    const double d = (x - c).sqrnorm();
    if (d < best) best = d, out = x;
  }
  return best < INFINITY;
}

// Rotation of v (orthogonal to unit axis t) about t by angle a.
Vec3 rotate(const Vec3& v, const Vec3& t, double a) { return std::cos(a) * v + std::sin(a) * OpenMesh::cross(t, v); }

// One rib's open profile: the arc from the rim-0 crossing to the rim-1 crossing about the centre.
struct Arc {
  Vec3 centre, tangent, e0;  // e0: unit direction to the rim-0 crossing
  double r0 = 0, r1 = 0;     // distances of the two crossings
  double angle = 0;          // signed, about tangent
  double radius = 0;         // fitted signed radius
};

bool rib_arc(const Spine& spine, const BlendFrame& f, const std::vector<Vec3>& pos, double s, bool long_arc, Arc& a) {
  spine.at(s, a.centre, a.tangent, a.radius);
  const bool closed = f.kind == BlendFrame::Kind::ClosedFillet;
  Vec3 p0, p1;
  if (!cross_plane(f.rim0, closed, pos, a.centre, a.tangent, p0) || !cross_plane(f.rim1, closed, pos, a.centre, a.tangent, p1))
    return false;
  Vec3 u0 = p0 - a.centre, u1 = p1 - a.centre;
  u0 -= OpenMesh::dot(u0, a.tangent) * a.tangent;
  u1 -= OpenMesh::dot(u1, a.tangent) * a.tangent;
  a.r0 = u0.norm();
  a.r1 = u1.norm();
  const double r = std::abs(a.radius);
  // The rims must lie on the fitted circle (a loose bound: rims are where the fit is weakest).
  if (!(a.r0 > 0.5 * r && a.r0 < 1.5 * r && a.r1 > 0.5 * r && a.r1 < 1.5 * r)) return false;
  a.e0 = u0 / a.r0;
  a.angle = std::atan2(OpenMesh::dot(OpenMesh::cross(u0, u1), a.tangent), OpenMesh::dot(u0, u1));
  if (long_arc) a.angle = a.angle > 0 ? a.angle - kTwoPi : a.angle + kTwoPi;
  return std::abs(a.angle) > 1e-6;
}

bool is_open_profile(BlendFrame::Kind k) { return k == BlendFrame::Kind::Fillet || k == BlendFrame::Kind::ClosedFillet; }
bool is_closed_spine(BlendFrame::Kind k) { return k == BlendFrame::Kind::ClosedFillet || k == BlendFrame::Kind::Torus; }

// The spine interval the fishbone covers: between the ends' mean positions, or all of a loop.
bool spine_range(const Spine& spine, const BlendFrame& f, const std::vector<Vec3>& pos, double& s0, double& s1) {
  if (is_closed_spine(f.kind)) {
    s0 = 0;
    s1 = spine.length();
  } else {
    s0 = mean_param(spine, f.end0, pos);
    s1 = mean_param(spine, f.end1, pos);
  }
  return s1 - s0 > 0;
}

bool wants_long_arc(const Blend& b) {
  std::size_t n = 0;
  for (const BlendProfile& p : b.spine) n += p.opening_angle > std::numbers::pi && p.opening_angle < kTwoPi;
  return 2 * n > b.spine.size();
}

class Stitcher {
 public:
  Stitcher(BlendPatch& p, const std::vector<Vec3>& pos, const std::vector<Vec3>& normals)
      : p_(p), pos_(pos), normals_(normals) {}

  const Vec3& point(int id) const { return id >= 0 ? pos_[static_cast<std::size_t>(id)] : p_.points[static_cast<std::size_t>(-1 - id)]; }
  const Vec3& normal(int id) const {
    return id >= 0 ? normals_[static_cast<std::size_t>(id)] : p_.normals[static_cast<std::size_t>(-1 - id)];
  }

  // Triangulates between chains P and Q (the polygon P forward, Q backward), shorter diagonal
  // first.
  void zigzag(const std::vector<int>& P, const std::vector<int>& Q) {
    std::size_t i = 0, j = 0;
    while (i + 1 < P.size() || j + 1 < Q.size()) {
      bool advance_p;
      if (i + 1 == P.size()) advance_p = false;
      else if (j + 1 == Q.size()) advance_p = true;
      else {
        // The shorter diagonal, unless its triangle turns from the surface where the other does not
        // (a jagged end or rim).
        const double fp = agreement({P[i], P[i + 1], Q[j]}), fq = agreement({P[i], Q[j + 1], Q[j]});
        if (std::min(fp, fq) < 0.9 && std::abs(fp - fq) > 0.05) advance_p = fp > fq;
        else advance_p = (point(P[i + 1]) - point(Q[j])).sqrnorm() <= (point(P[i]) - point(Q[j + 1])).sqrnorm();
      }
      if (advance_p) p_.tris.push_back({P[i], P[i + 1], Q[j]}), ++i;
      else p_.tris.push_back({P[i], Q[j + 1], Q[j]}), ++j;
    }
  }

  // The same between two loops: Q starts at the vertex nearest P's first, both run the same way.
  void zigzag_loops(std::vector<int> P, std::vector<int> Q) {
    std::size_t best = 0;
    double d = INFINITY;
    for (std::size_t k = 0; k < Q.size(); ++k) {
      const double dk = (point(Q[k]) - point(P[0])).sqrnorm();
      if (dk < d) d = dk, best = k;
    }
    std::rotate(Q.begin(), Q.begin() + static_cast<std::ptrdiff_t>(best), Q.end());
    if (OpenMesh::dot(turning(P), turning(Q)) < 0) std::reverse(Q.begin() + 1, Q.end());
    P.push_back(P[0]);
    Q.push_back(Q[0]);
    zigzag(P, Q);
  }

  // Turns the triangles from `first` on to agree (in the majority) with the expected normals.
  void orient_from(std::size_t first) {
    double agree = 0;
    for (std::size_t k = first; k < p_.tris.size(); ++k) agree += OpenMesh::dot(face_normal(p_.tris[k]), expected(p_.tris[k]));
    if (agree < 0)
      for (std::size_t k = first; k < p_.tris.size(); ++k) std::swap(p_.tris[k][1], p_.tris[k][2]);
  }

  // Why a triangle is unusable, or empty.
  std::string check() const {
    for (const auto& t : p_.tris) {
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return "a stitch triangle repeats a vertex";
      const Vec3 n = face_normal(t);
      if (!(n.norm() > 0)) return "a degenerate triangle";
      if (OpenMesh::dot(n.normalized(), expected(t)) < 0.5) return "a triangle turned more than 60 degrees from the fitted surface";
    }
    return {};
  }

 private:
  // Cosine between a triangle's normal and the expected one (-1 when degenerate).
  double agreement(const std::array<int, 3>& t) const {
    const Vec3 n = face_normal(t);
    return n.norm() > 0 ? OpenMesh::dot(n.normalized(), expected(t)) : -1;
  }
  Vec3 face_normal(const std::array<int, 3>& t) const {
    return OpenMesh::cross(point(t[1]) - point(t[0]), point(t[2]) - point(t[0]));
  }
  Vec3 expected(const std::array<int, 3>& t) const {
    const Vec3 n = normal(t[0]) + normal(t[1]) + normal(t[2]);
    return n.norm() > 0 ? n.normalized() : n;
  }
  Vec3 turning(const std::vector<int>& loop) const {
    Vec3 c(0, 0, 0), n(0, 0, 0);
    for (int v : loop) c += point(v);
    c /= static_cast<double>(loop.size());
    for (std::size_t k = 0; k < loop.size(); ++k) n += OpenMesh::cross(point(loop[k]) - c, point(loop[(k + 1) % loop.size()]) - c);
    return n;
  }

  BlendPatch& p_;
  const std::vector<Vec3>& pos_;
  const std::vector<Vec3>& normals_;
};

}  // namespace

const char* kind_name(BlendFrame::Kind k) {
  switch (k) {
    case BlendFrame::Kind::Fillet: return "fillet";
    case BlendFrame::Kind::ClosedFillet: return "closed_fillet";
    case BlendFrame::Kind::Cylinder: return "cylinder";
    case BlendFrame::Kind::Torus: return "torus";
  }
  return "fillet";
}

BlendFrame frame_blend(const Blend& b, const Spine& spine, const std::vector<Vec3>& pos) {
  BlendFrame f;
  using K = BlendFrame::Kind;
  f.kind = b.closed_spine ? (b.closed_profile ? K::Torus : K::ClosedFillet) : (b.closed_profile ? K::Cylinder : K::Fillet);
  if (b.spine.empty()) {
    f.failure = "no spine";
    return f;
  }
  for (const auto& loop : b.boundary_loops) {
    std::vector<int> sorted = loop;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      f.failure = "its boundary touches itself";
      return f;
    }
  }
  const std::size_t loops = b.boundary_loops.size();
  switch (f.kind) {
    case K::Torus:
      if (loops != 0) f.failure = "a closed profile on a closed spine with a boundary";
      break;
    case K::Cylinder:
      if (loops != 2) {
        f.failure = "a closed profile with " + std::to_string(loops) + " boundary loops (not 2 ends)";
        break;
      }
      f.end0 = b.boundary_loops[0];
      f.end1 = b.boundary_loops[1];
      if (mean_param(spine, f.end0, pos) > mean_param(spine, f.end1, pos)) std::swap(f.end0, f.end1);
      break;
    case K::ClosedFillet:
      if (loops != 2 || b.rims.size() != 2 || b.end_edges != 0) {
        f.failure = "a closed spine whose boundary is not two rim loops";
        break;
      }
      f.rim0 = b.boundary_loops[0];
      f.rim1 = b.boundary_loops[1];
      if (!runs_forward(spine, f.rim0, pos)) std::reverse(f.rim0.begin(), f.rim0.end());
      if (!runs_forward(spine, f.rim1, pos)) std::reverse(f.rim1.begin(), f.rim1.end());
      break;
    case K::Fillet: {
      if (loops != 1 || b.rims.size() != 2) {
        f.failure = std::to_string(loops) + " boundary loops and " + std::to_string(b.rims.size()) + " rims (a fillet has 1 and 2)";
        break;
      }
      const auto& loop = b.boundary_loops[0];
      std::unordered_map<int, std::size_t> at;
      for (std::size_t i = 0; i < loop.size(); ++i) at[loop[i]] = i;
      const auto& A = b.rims[0];
      const auto& B = b.rims[1];
      if (A.size() < 2 || B.size() < 2) {
        f.failure = "a rim without an edge";
        break;
      }
      std::vector<int> e1 = cyclic_run(loop, at[A.back()], at[B.front()]);
      std::vector<int> e2 = cyclic_run(loop, at[B.back()], at[A.front()]);
      const bool a_up = spine.param(pos[static_cast<std::size_t>(A.front())]) < spine.param(pos[static_cast<std::size_t>(A.back())]);
      f.rim0 = A;
      f.rim1 = B;
      if (a_up) {
        std::reverse(f.rim1.begin(), f.rim1.end());
        f.end1 = e1;
        f.end0.assign(e2.rbegin(), e2.rend());
      } else {
        std::reverse(f.rim0.begin(), f.rim0.end());
        f.end0 = e1;
        f.end1.assign(e2.rbegin(), e2.rend());
      }
      const double r1a = spine.param(pos[static_cast<std::size_t>(f.rim1.front())]);
      const double r1b = spine.param(pos[static_cast<std::size_t>(f.rim1.back())]);
      if (!(r1a < r1b)) f.failure = "its rims do not run along the spine";
      break;
    }
  }
  return f;
}

void plan_fishbone(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                   const FishboneParams& params, BlendPatch& out) {
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, frame, pos, s0, s1)) {
    out.failure = "its ends are not apart along the spine";
    return;
  }
  // Equal face count with isotropic triangles of edge `size`: a quad w × (aspect·w) is two of
  // them (2 · √3/4 size²).
  const double w_target = params.size * std::sqrt(0.5 * std::sqrt(3.0) / params.max_aspect);
  const bool open_profile = is_open_profile(frame.kind), long_arc = wants_long_arc(b);
  std::size_t n = open_profile ? 2 : 3;
  double length_angle_max = 0;  // largest rho·angle over the sampled ribs
  constexpr int kSamples = 16;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = s0 + (s1 - s0) * (0.5 + i) / (kSamples + 1);
    double angle = kTwoPi, rho = 0;
    if (open_profile) {
      Arc a;
      if (!rib_arc(spine, frame, pos, s, long_arc, a)) {
        out.failure = "a rib does not reach both rims on the fitted circle";
        return;
      }
      angle = std::abs(a.angle);
      rho = std::max(a.r0, a.r1);
    } else {
      Vec3 c, t;
      double r;
      spine.at(s, c, t, r);
      rho = std::abs(r);
    }
    length_angle_max = std::max(length_angle_max, rho * angle);
    n = std::max({n, static_cast<std::size_t>(std::ceil(angle / params.max_jump_rad - 1e-9)),
                  static_cast<std::size_t>(std::ceil(rho * angle / w_target - 1e-9))});
  }
  const double w = length_angle_max / static_cast<double>(n);
  double h = params.max_aspect * w;
  const double k = spine.max_curvature();
  if (k > 0) h = std::min(h, std::max(params.max_jump_rad / k, w / params.max_aspect));
  const double len = s1 - s0;
  const std::size_t m = std::max<std::size_t>(is_closed_spine(frame.kind) ? 3 : 2, static_cast<std::size_t>(std::ceil(len / h - 1e-9)));
  out.segments = n;
  out.spacing = len / static_cast<double>(m);
  out.ribs = is_closed_spine(frame.kind) ? m : m - 1;
}

void trim_rim_jogs(const Blend& b, const Spine& spine, BlendFrame& f, const std::vector<Vec3>& pos, const BlendPatch& plan) {
  if (f.kind != BlendFrame::Kind::Fillet || plan.segments == 0) return;
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, f, pos, s0, s1)) return;
  const bool long_arc = wants_long_arc(b);
  // A rim vertex is a jog when, seen in the nearest interior rib's plane, it is more than a quarter
  // of a profile step up the arc from its rim.
  auto jog = [&](int v, bool side1) {
    const Vec3& p = pos[static_cast<std::size_t>(v)];
    const double s = std::clamp(spine.param(p), s0 + plan.spacing, std::max(s0 + plan.spacing, s1 - plan.spacing));
    Arc a;
    if (!rib_arc(spine, f, pos, s, long_arc, a)) return false;
    Vec3 d = p - a.centre;
    d -= OpenMesh::dot(d, a.tangent) * a.tangent;
    const double theta = std::atan2(OpenMesh::dot(OpenMesh::cross(a.e0, d), a.tangent), OpenMesh::dot(a.e0, d));
    const double off = side1 ? std::abs(theta - a.angle) : std::abs(theta);
    return off > 0.25 * std::abs(a.angle) / static_cast<double>(plan.segments);
  };
  while (f.rim0.size() > 2 && jog(f.rim0[0], false)) {
    f.rim0.erase(f.rim0.begin());
    f.end0.insert(f.end0.begin(), f.rim0[0]);
  }
  while (f.rim0.size() > 2 && jog(f.rim0.back(), false)) {
    f.rim0.pop_back();
    f.end1.insert(f.end1.begin(), f.rim0.back());
  }
  while (f.rim1.size() > 2 && jog(f.rim1[0], true)) {
    f.rim1.erase(f.rim1.begin());
    f.end0.push_back(f.rim1[0]);
  }
  while (f.rim1.size() > 2 && jog(f.rim1.back(), true)) {
    f.rim1.pop_back();
    f.end1.push_back(f.rim1.back());
  }
}

BlendPatch build_fishbone(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                          const std::vector<Vec3>& normals, const BlendPatch& plan) {
  BlendPatch p;
  p.segments = plan.segments;
  p.ribs = plan.ribs;
  p.spacing = plan.spacing;
  double s0 = 0, s1 = 0;
  if (!spine_range(spine, frame, pos, s0, s1)) {
    p.failure = "its ends are not apart along the spine";
    return p;
  }
  const std::size_t n = p.segments, J = p.ribs;
  const bool open_profile = is_open_profile(frame.kind), closed_spine = is_closed_spine(frame.kind);
  const bool long_arc = wants_long_arc(b);
  const std::size_t rows = open_profile ? n - 1 : n;  // new samples per rib
  auto rib_s = [&](std::size_t j) { return closed_spine ? s0 + (s1 - s0) * static_cast<double>(j) / static_cast<double>(J)
                                                        : s0 + p.spacing * static_cast<double>(j + 1); };
  // Closed profiles: a reference direction carried from rib to rib (parallel transport), its
  // turn around a closed spine spread evenly so the last rib meets the first.
  std::vector<Vec3> ref(J);
  std::vector<Vec3> centres(J), tangents(J);
  std::vector<double> radii(J);
  for (std::size_t j = 0; j < J; ++j) spine.at(rib_s(j), centres[j], tangents[j], radii[j]);
  if (!open_profile) {
    Vec3 v;
    plane_basis(tangents[0], ref[0], v);
    for (std::size_t j = 1; j < J; ++j) {
      Vec3 e = ref[j - 1] - OpenMesh::dot(ref[j - 1], tangents[j]) * tangents[j];
      ref[j] = e.norm() > 0 ? e.normalized() : ref[j - 1];
    }
    if (closed_spine) {
      Vec3 e = ref[J - 1] - OpenMesh::dot(ref[J - 1], tangents[0]) * tangents[0];
      e.normalize();
      const double twist = std::atan2(OpenMesh::dot(OpenMesh::cross(e, ref[0]), tangents[0]), OpenMesh::dot(e, ref[0]));
      for (std::size_t j = 1; j < J; ++j) ref[j] = rotate(ref[j], tangents[j], twist * static_cast<double>(j) / static_cast<double>(J));
    }
  }
  p.points.reserve(J * rows);
  for (std::size_t j = 0; j < J; ++j) {
    const double sign = radii[j] >= 0 ? 1 : -1;
    if (open_profile) {
      Arc a;
      if (!rib_arc(spine, frame, pos, rib_s(j), long_arc, a)) {
        p.failure = "a rib does not reach both rims on the fitted circle";
        return p;
      }
      p.step_rad = std::max(p.step_rad, std::abs(a.angle) / static_cast<double>(n));
      for (std::size_t k = 1; k < n; ++k) {
        const double w = static_cast<double>(k) / static_cast<double>(n);
        const Vec3 d = rotate(a.e0, a.tangent, w * a.angle);
        p.points.push_back(a.centre + ((1 - w) * a.r0 + w * a.r1) * d);
        p.normals.push_back(sign * d);
      }
    } else {
      p.step_rad = kTwoPi / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 d = rotate(ref[j], tangents[j], kTwoPi * static_cast<double>(k) / static_cast<double>(n));
        p.points.push_back(centres[j] + std::abs(radii[j]) * d);
        p.normals.push_back(sign * d);
      }
    }
  }
  // g(j, r): the new sample r (0-based) of rib j.
  auto g = [&](std::size_t j, std::size_t r) { return -1 - static_cast<int>(j * rows + r); };
  auto row = [&](std::size_t r) {
    std::vector<int> v;
    for (std::size_t j = 0; j < J; ++j) v.push_back(g(j, r));
    return v;
  };
  auto column = [&](std::size_t j) {
    std::vector<int> v;
    for (std::size_t r = 0; r < rows; ++r) v.push_back(g(j, r));
    return v;
  };
  Stitcher st(p, pos, normals);
  std::size_t unit = 0;
  auto next_unit = [&] {
    st.orient_from(unit);
    unit = p.tris.size();
  };
  // The grid: quads (j, r) (j+1, r) (j+1, r+1) (j, r+1), all split along the same diagonal.
  const std::size_t jq = closed_spine ? J : J - 1, rq = open_profile ? rows - 1 : rows;
  for (std::size_t j = 0; j < jq; ++j)
    for (std::size_t r = 0; r < rq; ++r) {
      const int A = g(j, r), B = g((j + 1) % J, r), C = g((j + 1) % J, (r + 1) % rows), D = g(j, (r + 1) % rows);
      p.tris.push_back({A, B, D});
      p.tris.push_back({B, C, D});
    }
  next_unit();
  if (open_profile) {
    if (closed_spine) {
      st.zigzag_loops(frame.rim0, row(0));
      next_unit();
      st.zigzag_loops(row(rows - 1), frame.rim1);
      next_unit();
    } else {
      st.zigzag(frame.rim0, row(0));
      next_unit();
      st.zigzag(row(rows - 1), frame.rim1);
      next_unit();
      p.strip_tris = p.tris.size();
      st.zigzag(column(0), frame.end0);
      next_unit();
      st.zigzag(frame.end1, column(J - 1));
      next_unit();
    }
  } else if (!closed_spine) {
    p.strip_tris = p.tris.size();
    st.zigzag_loops(column(0), frame.end0);
    next_unit();
    st.zigzag_loops(frame.end1, column(J - 1));
    next_unit();
  }
  if (closed_spine) p.strip_tris = p.tris.size();
  p.failure = st.check();
  return p;
}

}  // namespace meshprep::blends
