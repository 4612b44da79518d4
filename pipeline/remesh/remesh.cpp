// The remesh stage's entry: parameter checks, the reference, feature recovery, features (from the
// mesh's properties or detected by the features stage's detector), per-vertex sizes (uniform, or
// curvature-adaptive; capped by the feature lines' lengths; graded), the Botsch-Kobbelt rounds, and the achieved numbers.
#include "pipeline/remesh.h"

#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/mesh_crossings.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "pipeline/curvature.h"
#include "pipeline/features.h"
#include "pipeline/remesh/detail.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace meshprep {

using namespace remesh_detail;

namespace {

// Sizes of L(b) <= L(a) + (g − 1)|ab| over the edges, relaxed until nothing changes.
void grade_sizes(State& s) {
  Mesh& m = s.mesh;
  const double g = s.params.gradation - 1.0;
  for (int pass = 0; pass < 1000; ++pass) {
    bool changed = false;
    for (auto e : m.edges()) {
      const HalfedgeHandle h = m.halfedge_handle(e, 0);
      const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
      const double len = (m.point(a) - m.point(b)).norm();
      double& la = m.property(s.size, a);
      double& lb = m.property(s.size, b);
      if (lb > la + g * len) lb = la + g * len, changed = true;
      else if (la > lb + g * len) la = lb + g * len, changed = true;
    }
    if (!changed) break;
  }
}

// Feature size: a feature line between two corners (or line ends) of length l caps the sizes of
// its vertices at l, a closed line without corners at a third of its length, so short CAD lines
// and small holes are not spanned by slivers. Returns whether any size was lowered.
bool cap_sizes_by_feature_lines(State& s) {
  Mesh& m = s.mesh;
  bool lowered = false;
  std::vector<std::uint8_t> visited(m.n_halfedges(), 0);
  std::vector<VertexHandle> chain;
  auto next_on_line = [&](HalfedgeHandle in) {  // the feature halfedge leaving to(in), not back
    const VertexHandle w = m.to_vertex_handle(in);
    for (auto oh : m.voh_range(w))
      if (oh != m.opposite_halfedge_handle(in) && s.is_feature(m.edge_handle(oh))) return HalfedgeHandle(oh);
    return HalfedgeHandle();
  };
  auto walk = [&](HalfedgeHandle start, bool closed) {
    chain.clear();
    double length = 0;
    HalfedgeHandle h = start;
    for (std::size_t step = 0; step < m.n_edges() && h.is_valid(); ++step) {
      visited[h.idx()] = visited[m.opposite_halfedge_handle(h).idx()] = 1;
      length += m.calc_edge_length(h);
      chain.push_back(m.from_vertex_handle(h));
      const VertexHandle w = m.to_vertex_handle(h);
      if (s.fixed(w)) break;
      h = next_on_line(h);
      if (h == start) break;
    }
    if (!closed) chain.push_back(m.to_vertex_handle(h.is_valid() ? h : start));
    const double cap = closed ? length / 3 : length;
    for (const VertexHandle v : chain) {
      double& l = m.property(s.size, v);
      if (cap < l) l = cap, lowered = true;
    }
  };
  for (auto v : m.vertices()) {
    if (!s.fixed(v)) continue;
    for (auto oh : m.voh_range(v))
      if (s.is_feature(m.edge_handle(oh)) && !visited[oh.idx()]) walk(oh, false);
  }
  for (auto v : m.vertices()) {
    if (s.cls(v) != VertexClass::Line) continue;
    for (auto oh : m.voh_range(v))
      if (s.is_feature(m.edge_handle(oh)) && !visited[oh.idx()]) walk(oh, true);
  }
  return lowered;
}

// Adaptive sizes from |kmax| (v:kmax, else fitted here), clamped, then graded by relaxing
// L(b) <= L(a) + (g − 1)|ab| over the edges until nothing changes.
void adaptive_sizes(State& s, double lmin, double lmax, double err) {
  Mesh& m = s.mesh;
  std::vector<double> kmax(m.n_vertices(), 0);
  OpenMesh::VPropHandleT<double> hk;
  if (m.get_property_handle(hk, kVertexKmax)) {
    for (auto v : m.vertices()) kmax[v.idx()] = m.property(hk, v);
  } else {
    std::vector<Vec3> normals;
    std::vector<double> areas;
    compute_face_geometry(m, normals, areas);
    std::vector<std::uint8_t> feat(m.n_edges(), 0);
    for (auto e : m.edges()) feat[e.idx()] = s.is_feature(e);
    kmax = compute_curvature(m, normals, areas, feat, 2).kmax;
  }
  for (auto v : m.vertices()) {
    const double k = std::abs(kmax[v.idx()]);
    double l = lmax;
    if (k > 0) {
      const double r = 1.0 / k;
      l = r > err ? 2.0 * std::sqrt(err * (2.0 * r - err)) : lmin;
    }
    m.property(s.size, v) = std::clamp(l, lmin, lmax);
  }
}

void mesh_stats(const State& s, RemeshResult& r) {
  const Mesh& m = s.mesh;
  // Smallest angle overall and of faces without a fixed vertex (after the final compaction).
  using MinPair = std::pair<double, double>;
  const MinPair amin = parallel_reduce_range(
      m.n_faces(), MinPair(M_PI, M_PI),
      [&](std::size_t b, std::size_t e) {
        MinPair acc(M_PI, M_PI);
        for (std::size_t i = b; i < e; ++i) {
          Vec3 q[3];
          bool corner = false;
          int k = 0;
          for (auto v : m.fv_range(FaceHandle(static_cast<int>(i)))) {
            corner |= s.fixed(v);
            q[k++] = m.point(v);
          }
          const double a = geom::triangle_angles(q[0], q[1], q[2]).min();
          acc.first = std::min(acc.first, a);
          if (!corner) acc.second = std::min(acc.second, a);
        }
        return acc;
      },
      [](const MinPair& x, const MinPair& y) { return MinPair(std::min(x.first, y.first), std::min(x.second, y.second)); });
  r.min_angle_deg = geom::rad_to_deg(amin.first);
  r.min_angle_non_corner_deg = geom::rad_to_deg(amin.second);
  std::size_t interior = 0, six = 0;
  for (auto v : m.vertices()) {
    if (m.is_boundary(v) || m.is_isolated(v)) continue;
    ++interior;
    six += m.valence(v) == 6;
  }
  r.valence6_share = interior ? double(six) / double(interior) : 0;
  r.feature_edges_out = 0;
  for (auto e : m.edges()) r.feature_edges_out += s.is_feature(e);
  r.corners = 0;
  for (auto v : m.vertices()) r.corners += s.fixed(v);
}

// With `walk` (over `ref`, whose faces the hint_face property indexes: the last projections),
// each vertex's query is a local walk from its hint and each face centroid's from its first
// vertex's answer (the same closest points as Embree's unless the reference comes back within
// a twentieth of a face's altitude, see ReferenceWalk); without, plain Embree queries.
double max_distance(const Mesh& m, const ReferenceSurface& ref, const ReferenceWalk* walk,
                    const OpenMesh::VPropHandleT<std::uint32_t>& hint) {
  const std::size_t nf = m.n_faces(), nv = m.n_vertices();
  std::vector<std::uint32_t> vface(walk ? nv : 0, ~0u);
  auto query = [&](const Vec3& p, std::uint32_t start) {
    return walk ? walk->closest_point(p, start, nullptr) : ref.closest_point(p);
  };
  const double dv = parallel_reduce_range(
      nv, 0.0,
      [&](std::size_t b, std::size_t e) {
        double d = 0;
        for (std::size_t i = b; i < e; ++i) {
          const VertexHandle v(static_cast<int>(i));
          const ClosestPoint cp = query(m.point(v), walk ? m.property(hint, v) : ~0u);
          if (walk) vface[i] = cp.face;
          d = std::max(d, cp.distance);
        }
        return d;
      },
      [](double a, double b) { return std::max(a, b); });
  const double df = parallel_reduce_range(
      nf, 0.0,
      [&](std::size_t b, std::size_t e) {
        double d = 0;
        for (std::size_t i = b; i < e; ++i) {
          Vec3 c(0, 0, 0);
          VertexHandle first;
          for (auto v : m.fv_range(FaceHandle(static_cast<int>(i)))) {
            if (!first.is_valid()) first = v;
            c += m.point(v);
          }
          d = std::max(d, query(c / 3.0, walk ? vface[std::size_t(first.idx())] : ~0u).distance);
        }
        return d;
      },
      [](double a, double b) { return std::max(a, b); });
  return std::max(dv, df);
}

// Bounded memory before allocation: at uniform size L the output has about area / (√3/4 L²)
// faces, and a remesh job peaks at about kBytesPerFace per output face (measured: 1M faces in,
// 1.1M out: 0.80 GB; 3.2M out: 2.07 GB). Past the memory the job may count on it is refused
// (exit 5, naming the size parameter) instead of growing until the machine kills it
// (target_edge_length 1e-9 on fandisk grew to 24 GB). Adaptive sizes are not estimated.
void check_memory(const Mesh& mesh, const RemeshParams& params, double L) {
  if (params.adaptive || !(L > 0)) return;
  constexpr double kBytesPerFace = 600;
  double area = 0;
  for (auto f : mesh.faces()) {
    auto it = mesh.cfv_iter(f);
    const Vec3 a = mesh.point(*it), b = mesh.point(*++it), c = mesh.point(*++it);
    area += 0.5 * OpenMesh::cross(b - a, c - a).norm();
  }
  const double faces = area / (0.25 * std::sqrt(3.0) * L * L);
  const double need = faces * kBytesPerFace, have = static_cast<double>(memory_available_bytes());
  if (!(need <= have)) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "edge length %g on an area of %g makes about %.3g faces, about %.3g GB, over the %.3g GB this job may use "
                  "(physical memory, or the address-space limit)",
                  L, area, faces, need / 1e9, have / 1e9);
    throw Error(ExitCode::ResourceLimit, params.target_edge_length > 0 ? "remesh.target_edge_length" : "remesh.target_edge_length_rel",
                text);
  }
}

// Chamfered (aliased) sharp edges recovered when asked: the recovered mesh is then the shape to
// keep, so it becomes the projection reference (hints are its face indices) and its features are
// re-detected. Returns the recovered corner points.
std::vector<VertexHandle> recover_sharp_edges(Mesh& mesh, const RemeshParams& params, RemeshResult& r,
                                              std::shared_ptr<const ReferenceSurface>& projection, bool& hints_are_indices) {
  std::vector<VertexHandle> recovered_corners;
  if (params.recover_features && recover_features(mesh, params, r, recovered_corners) > 0) {
    projection = std::make_shared<const ReferenceSurface>(mesh);
    hints_are_indices = true;
    OpenMesh::EPropHandleT<bool> ef;
    if (mesh.get_property_handle(ef, kEdgeFeature)) mesh.remove_property(ef);
  }
  return recovered_corners;
}

// Features from the mesh's properties, else detected by the features stage's detector; vertex
// classes (recovered corner points stay corners, whatever lines the re-detection found) and
// regions into `s`. Returns the handles, for the curvature properties removed at the end.
FeatureHandles setup_features(State& s, const std::vector<VertexHandle>& recovered_corners, RemeshResult& r, Context& ctx) {
  Mesh& mesh = s.mesh;
  const RemeshParams& params = s.params;
  FeatureHandles fh = find_feature_properties(mesh);
  r.features_from_property = fh.edge_feature.is_valid();
  if (!fh.edge_feature.is_valid()) {
    FeaturesParams fp;
    fp.angle_deg = params.feature_angle_deg;
    fp.corner_angle_deg = params.corner_angle_deg;
    fp.curvature = false;
    const ProgressScope detection(ctx, 0.02, 0.1);  // a part of remesh's progress, under its name
    detect_features(mesh, fp, ctx);
    fh = find_feature_properties(mesh);
  }
  if (r.recovered_feature_vertices > 0) {
    r.recovered_feature_edges = 0;
    for (auto e : mesh.edges()) r.recovered_feature_edges += mesh.property(fh.edge_feature, e);
    r.features_from_property = false;  // the input's e:feature (if any) described the chamfer
  }
  s.feature = fh.edge_feature;
  s.line = fh.edge_line;
  if (fh.vertex_class.is_valid()) {
    s.vclass = fh.vertex_class;
  } else {
    mesh.add_property(s.vclass, kVertexClass);
    classify_vertices(s, params.corner_angle_deg);
  }
  for (const VertexHandle v : recovered_corners) mesh.property(s.vclass, v) = std::uint8_t(VertexClass::Corner);
  s.region = region_property(mesh);
  for (auto e : mesh.edges()) r.feature_edges_in += s.is_feature(e);
  return fh;
}

// Resampled blends stay as they are (State::locked); their vertices' sizes are their strip's own
// edge lengths, so the sizes around grade to the rims.
bool setup_locks(State& s) {
  Mesh& m = s.mesh;
  if (!m.get_property_handle(s.blend, kFaceBlend)) return false;
  bool any = false;
  for (auto f : m.faces()) any = any || m.property(s.blend, f) > 0;
  if (!any) {
    s.blend.reset();
    return false;
  }
  m.add_property(s.locked_vertex);
  for (auto v : m.vertices()) m.property(s.locked_vertex, v) = 0;
  for (auto f : m.faces())
    if (m.property(s.blend, f) > 0)
      for (auto v : m.fv_range(f)) m.property(s.locked_vertex, v) = 1;
  return true;
}

void size_locked_vertices(State& s) {
  Mesh& m = s.mesh;
  for (auto v : m.vertices()) {
    if (!s.locked(v)) continue;
    double sum = 0;
    int k = 0;
    for (auto oh : m.voh_range(v))
      if (s.locked(m.edge_handle(oh))) sum += m.calc_edge_length(oh), ++k;
    if (k > 0) m.property(s.size, v) = sum / k;
  }
}

// Per-vertex sizes: uniform L, or curvature-adaptive; capped by the feature lines' lengths (never
// under the floor); graded. Returns the floor, min(L, min_edge_length).
double set_sizes(State& s, double L, double diag, RemeshResult& r) {
  Mesh& mesh = s.mesh;
  const RemeshParams& params = s.params;
  if (params.adaptive) {
    const double lmin = resolve_length(params.min_edge_length, params.min_edge_length_rel, diag);
    const double lmax_set = resolve_length(params.max_edge_length, params.max_edge_length_rel, diag);
    const double lmax = lmax_set > 0 ? lmax_set : L;
    const double err = resolve_length(params.approximation_error, params.approximation_error_rel, diag);
    adaptive_sizes(s, std::min(lmin, lmax), lmax, err);
    r.target_edge_length = lmax;
  } else {
    for (auto v : mesh.vertices()) mesh.property(s.size, v) = L;
  }
  const double floor_size = std::min(L, resolve_length(params.min_edge_length, params.min_edge_length_rel, diag));
  if (params.feature_sizing) {
    if (cap_sizes_by_feature_lines(s))
      for (auto v : mesh.vertices()) mesh.property(s.size, v) = std::max(mesh.property(s.size, v), floor_size);
  }
  if (s.locked_vertex.is_valid()) {
    size_locked_vertices(s);
    // Never under the remesh's own floor: a fine strip next to CAD needles would otherwise grade
    // them into stacks of slivers.
    const double floor_locked = std::min(L, resolve_length(params.min_edge_length, params.min_edge_length_rel, diag));
    for (auto v : mesh.vertices())
      if (s.locked(v)) mesh.property(s.size, v) = std::max(mesh.property(s.size, v), floor_locked);
  }
  if (params.adaptive || params.feature_sizing || s.locked_vertex.is_valid()) grade_sizes(s);
  r.min_size = INFINITY;
  r.max_size = 0;
  for (auto v : mesh.vertices()) {
    r.min_size = std::min(r.min_size, mesh.property(s.size, v));
    r.max_size = std::max(r.max_size, mesh.property(s.size, v));
  }
  return floor_size;
}

// Projection hints: an incident face when the projection reference is this mesh, else a query.
void set_projection_hints(State& s, bool hints_are_indices) {
  Mesh& m = s.mesh;
  parallel_for_each_index(m.n_vertices(), [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    std::uint32_t hint = ~0u;
    if (hints_are_indices) {
      for (auto f : m.vf_range(v)) { hint = std::uint32_t(f.idx()); break; }
    } else {
      const ClosestPoint cp = s.ref->closest_point(m.point(v));
      if (cp.found) hint = cp.face;
    }
    m.property(s.hint_face, v) = hint;
  });
}

// Share of the faces with an angle under min_deg.
double sliver_share(const Mesh& m, double min_deg) {
  if (m.n_faces() == 0) return 0;
  const double limit = geom::deg_to_rad(min_deg);
  const std::size_t slivers = parallel_reduce_range(
      m.n_faces(), std::size_t(0),
      [&](std::size_t begin, std::size_t end) {
        std::size_t n = 0;
        for (std::size_t i = begin; i < end; ++i) {
          const FaceHandle f(static_cast<int>(i));
          if (m.status(f).deleted()) continue;
          auto it = m.cfv_iter(f);
          const Vec3 a = m.point(*it), b = m.point(*++it), c = m.point(*++it);
          n += geom::triangle_angles(a, b, c).min() < limit;
        }
        return n;
      },
      [](std::size_t x, std::size_t y) { return x + y; });
  return static_cast<double>(slivers) / static_cast<double>(m.n_faces());
}

// The Botsch-Kobbelt rounds on the set-up state, read as pmp's uniform_remeshing: split long
// edges, collapse short ones, flip toward valence 6, relax and project; then the final polish.
// Each phase's time is added to the result.
class Rounds {
 public:
  Rounds(State& s, const std::vector<VertexHandle>& recovered_corners, double floor_size)
      : s_(s), m_(s.mesh), p_(s.params), r_(*s.result), recovered_corners_(recovered_corners), floor_size_(floor_size) {}

  // A needle tessellation (CAD strips of long slivers side by side, closer than L) would be
  // split into many times the target's vertices, most collapsed again: its short edges go first,
  // where a new edge may be long when the edge it replaces already was (wheel part: 34k edges
  // split to 1M before, 4.6 -> 1.6 s, same quality).
  void collapse_needles() {
    if (split_excess(s_) > 2.0) {
      const Timer t;
      const std::size_t collapsed = collapse_short_edges(s_, 0.8, true);
      r_.collapses += collapsed;
      deleted_vertices_ += collapsed;
      r_.collapse_time_s += t.elapsed_s();
    }
  }

  // The rounds are [0.1, 0.9] of the stage's progress, reported after each phase.
  void run(Context& ctx) {
    const auto done = [&](int it, int phases) { ctx.progress("remesh", 0.1 + 0.8 * (it + phases / 4.0) / p_.iterations); };
    for (int it = 0; it < p_.iterations; ++it) {
      ctx.check_cancel();
      split();
      done(it, 1);
      collapse();
      done(it, 2);
      flip();
      done(it, 3);
      relax();
      r_.iterations = it + 1;
      done(it, 4);
    }
    if (deleted_vertices_ > 0) m_.garbage_collection();
  }

  void polish() {
    const Timer t;
    if (p_.polish_angle_deg > 0) r_.polish_operations += polish_angles(s_, p_.polish_angle_deg, 5);
    r_.polish_time_s += t.elapsed_s();
  }

  // Crossings (remesh/untangle.cpp): half the size at the faces of self-intersecting pairs, two
  // more rounds and the polish, while the count falls; a round that does not lower it is undone
  // (the mesh as before it, with its properties). Sizes go down to L/64 there.
  void untangle(Context& ctx, double L) {
    if (p_.untangle_rounds <= 0) return;
    const Timer t;
    MeshCrossings c = find_mesh_crossings(m_, nullptr, ctx.cancel_flag());
    ctx.check_cancel();
    r_.crossings_found = c.pairs;
    for (int round = 0; round < p_.untangle_rounds && c.pairs > 0; ++round) {
      const Mesh before = m_;
      const std::size_t shrunk = shrink_sizes_at(s_, c.faces, 0.5, L / 64);
      if (shrunk == 0) break;
      grade_sizes(s_);
      for (int it = 0; it < 2; ++it) {
        ctx.check_cancel();
        split();
        collapse();
        flip();
        relax();
      }
      if (deleted_vertices_ > 0) m_.garbage_collection(), deleted_vertices_ = 0;
      polish();
      MeshCrossings next = find_mesh_crossings(m_, nullptr, ctx.cancel_flag());
      ctx.check_cancel();
      if (next.pairs >= c.pairs) {
        m_ = before;
        break;
      }
      r_.untangle_shrunk_vertices += shrunk;
      ++r_.untangle_rounds;
      c = std::move(next);
      ctx.progress("remesh", 0.92 + 0.08 * (round + 1) / p_.untangle_rounds);
    }
    r_.crossings_left = c.pairs;
    r_.untangle_time_s = t.elapsed_s();
  }

 private:
  void split() {
    const Timer t;
    // A CAD tessellation of caps and needles (long edges over a tiny width): splitting it to L
    // in one go splits the new edges to the far corners again and again (abc8 at half the
    // default size: 3.7M splits for a 144k-face output, 40 s). The first round on such an input
    // (over 1% of its faces under 5°) flips slivers after each split pass instead: 0.23M, 2 s.
    if (first_split_ && sliver_input_) {
      for (int pass = 0; pass < 64; ++pass) {
        const std::size_t n = split_long_edges(s_, 1);
        r_.splits += n;
        if (n == 0) break;
        r_.flips += flip_slivers(s_);
      }
    }
    first_split_ = false;
    r_.splits += split_long_edges(s_);
    // After the splits, as they cut the strips' long CAD edges to size.
    const StripResult strips = resolve_narrow_strips(s_, p_.feature_gap_ratio, p_.corner_angle_deg, floor_size_);
    r_.released_feature_edges += strips.released_edges;
    r_.strip_sized_vertices += strips.capped_vertices;
    if (strips.released_edges > 0)
      for (const VertexHandle v : recovered_corners_) m_.property(s_.vclass, v) = std::uint8_t(VertexClass::Corner);
    if (strips.capped_vertices > 0) grade_sizes(s_);
    r_.split_time_s += t.elapsed_s();
  }

  void collapse() {
    const Timer t;
    const std::size_t collapsed = collapse_short_edges(s_);
    r_.collapses += collapsed;
    const std::size_t merged = merge_close_fixed_vertices(s_, p_.feature_gap_ratio, p_.corner_angle_deg);
    r_.merged_fixed_vertices += merged;
    // Every phase skips deleted elements; compacting costs a pass over all elements and their
    // properties, worth it only when many went (the first rounds), and once at the end.
    deleted_vertices_ += collapsed + merged;
    if (deleted_vertices_ > m_.n_vertices() / 50) {
      m_.garbage_collection();
      deleted_vertices_ = 0;
    }
    r_.collapse_time_s += t.elapsed_s();
  }

  void flip() {
    const Timer t;
    r_.flips += flip_to_valence(s_);
    r_.flips += flip_slivers(s_);
    r_.flip_time_s += t.elapsed_s();
  }

  void relax() {
    const Timer t;
    r_.relax_reverted += relax_and_project(s_);
    r_.relax_time_s += t.elapsed_s();
  }

  State& s_;
  Mesh& m_;
  const RemeshParams& p_;
  RemeshResult& r_;
  const std::vector<VertexHandle>& recovered_corners_;
  const double floor_size_;
  std::size_t deleted_vertices_ = 0;
  bool first_split_ = true;
  const bool sliver_input_ = sliver_share(s_.mesh, 5.0) > 0.01;
};

// The achieved numbers (the distance with the projection's walk when it is over the measure's
// reference), and the mesh without the rounds' and the curvature properties.
void finish(State& s, FeatureHandles& fh, const ReferenceSurface& measure, bool measure_is_projection,
            RemeshResult& r) {
  Mesh& mesh = s.mesh;
  mesh_stats(s, r);
  r.faces_out = mesh.n_faces();
  r.vertices_out = mesh.n_vertices();
  r.max_distance = max_distance(mesh, measure, measure_is_projection ? &s.walk : nullptr, s.hint_face);
  mesh.remove_property(s.size);
  mesh.remove_property(s.hint_face);
  mesh.remove_property(s.hint_segment);
  if (s.locked_vertex.is_valid()) mesh.remove_property(s.locked_vertex);
  if (fh.kmin.is_valid()) mesh.remove_property(fh.kmin);
  if (fh.kmax.is_valid()) mesh.remove_property(fh.kmax);
  if (fh.dmin.is_valid()) mesh.remove_property(fh.dmin);
  if (fh.dmax.is_valid()) mesh.remove_property(fh.dmax);
  mesh.update_face_normals();
}

}  // namespace

RemeshResult remesh(Mesh& mesh, const RemeshParams& params, Context& ctx) {
  const Timer timer;
  check_params(remesh_param_table(), params, "remesh");
  ctx.check_cancel();
  RemeshResult r;
  r.faces_in = mesh.n_faces();
  r.vertices_in = mesh.n_vertices();
  if (mesh.n_faces() == 0) {
    r.time_s = timer.elapsed_s();
    return r;
  }
  for (auto f : mesh.faces())
    if (mesh.valence(f) != 3) throw Error(ExitCode::InvalidInput, "remesh", "face " + std::to_string(f.idx()) + " is not a triangle");
  ctx.check_cancel();
  mesh.garbage_collection();
  region_property(mesh);
  const double diag = bbox_diagonal(mesh);
  const double L = resolve_length(params.target_edge_length, params.target_edge_length_rel, diag);
  r.target_edge_length = L;
  check_memory(mesh, params, L);

  // Reference for the distance measure and for projection: the target surface (what an earlier
  // stage left, e.g. resample_blends), else the input, or ctx's with project_onto "reference".
  std::shared_ptr<const ReferenceSurface> measure = surface_to_follow(mesh, ctx, params.project_onto == "reference");
  bool hints_are_indices = !measure;  // projecting onto this mesh itself: its face indices
  if (!measure) measure = std::make_shared<const ReferenceSurface>(mesh);
  std::shared_ptr<const ReferenceSurface> projection = measure;

  State s(mesh, params);
  s.result = &r;
  const Timer recover_timer;
  const std::vector<VertexHandle> recovered_corners = recover_sharp_edges(mesh, params, r, projection, hints_are_indices);
  r.recover_time_s = recover_timer.elapsed_s();
  ctx.check_cancel();
  ctx.progress("remesh", 0.02);
  FeatureHandles fh = setup_features(s, recovered_corners, r, ctx);
  r.locked_faces = 0;
  if (setup_locks(s))
    for (auto f : mesh.faces()) r.locked_faces += s.locked(f);
  mesh.add_property(s.size);
  mesh.add_property(s.hint_face);
  mesh.add_property(s.hint_segment);
  s.ref = projection.get();
  s.walk.build(*s.ref);
  const double floor_size = set_sizes(s, L, diag, r);
  set_projection_hints(s, hints_are_indices);
  build_segments(s);
  r.setup_time_s = timer.elapsed_s() - r.recover_time_s;
  ctx.progress("remesh", 0.1);

  Rounds rounds(s, recovered_corners, floor_size);
  rounds.collapse_needles();
  rounds.run(ctx);
  rounds.polish();
  ctx.progress("remesh", 0.92);
  rounds.untangle(ctx, L);
  finish(s, fh, *measure, measure == projection, r);
  r.time_s = timer.elapsed_s();
  ctx.progress("remesh", 1.0);
  ctx.log().info("remesh: {} -> {} faces in {} iterations (L {:.4g}), {} splits, {} collapses, {} flips, min angle {:.2f} deg, "
                 "valence-6 {:.1f}%, max distance {:.3g}, {:.3f} s",
                 r.faces_in, r.faces_out, r.iterations, L, r.splits, r.collapses, r.flips, r.min_angle_deg,
                 100 * r.valence6_share, r.max_distance, r.time_s);
  return r;
}

}  // namespace meshprep
