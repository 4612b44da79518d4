// The decimate stage driver. Garland & Heckbert 1997 quadric edge collapse, organised as
// meshoptimizer's simplifier (Kapoulkine, meshoptimizer/src/simplifier.cpp): in each pass every
// edge gets its best collapse and error (in parallel), a counting sort on the error's float bits
// ranks them, and the cheapest are collapsed while their endpoints are unlocked, which makes each
// pass's collapses an independent set; adjacency is rebuilt between passes. Everything runs on
// flat arrays; the OpenMesh mesh is rebuilt once at the end with regions and feature properties.
//
// Guarantees (each collapse is checked against the current geometry before it is done):
// no face normal turns by 90° or more in one collapse, no face falls under degenerate_angle_deg
// unless one as thin was beside it already, the link condition holds (the result is manifold
// whenever the input is), no new fan face crosses a face of its 2-ring (faces further away are
// not tested), corners never move, feature lines keep only input line vertices, and with a
// distance bound E every output point is within E of the reference and every input vertex and
// quality-report face sample within E of the output.
#include "pipeline/decimate.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/mesh_crossings.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "pipeline/core/vertex_faces.h"
#include "pipeline/decimate/detail.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>

namespace meshprep {

using namespace decimate_detail;

namespace {

// Copies the mesh into the flat state; returns mesh vertex idx → state index.
std::vector<std::uint32_t> extract(const Mesh& mesh, State& s) {
  std::vector<std::uint32_t> vertex_of(mesh.n_vertices(), kNone);
  reserve_huge(s.pos, mesh.n_vertices());
  reserve_huge(s.tri, 3 * mesh.n_faces());
  reserve_huge(s.region, mesh.n_faces());
  OpenMesh::FPropHandleT<int> region_prop;
  const bool has_region = mesh.get_property_handle(region_prop, kFaceRegion);
  for (auto v : mesh.vertices()) {
    vertex_of[v.idx()] = static_cast<std::uint32_t>(s.pos.size());
    s.pos.push_back(mesh.point(v));
  }
  for (auto f : mesh.faces()) {
    std::size_t k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (++k > 3) break;
      s.tri.push_back(vertex_of[v.idx()]);
    }
    if (k != 3) throw Error(ExitCode::InvalidInput, "decimate", "face " + std::to_string(f.idx()) + " is not a triangle");
    s.region.push_back(has_region ? mesh.property(region_prop, f) : 0);
  }
  for (const Vec3& p : s.pos)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(ExitCode::InvalidInput, "decimate", "non-finite vertex coordinate");
  s.face_alive.assign(s.tri.size() / 3, 1);
  s.vertex_alive.assign(s.pos.size(), 1);
  s.live_faces = s.tri.size() / 3;
  return vertex_of;
}

// Vertex → alive faces, CSR by counting sort.
void build_adjacency(State& s) {
  const std::size_t n = s.pos.size(), m = s.tri.size() / 3;
  reserve_huge(s.adj_offset, n + 1);
  reserve_huge(s.adj_faces, 3 * m);
  build_vertex_faces(s.tri.data(), m, n, s.adj_offset, s.adj_faces, s.face_alive.data());
  s.merged_from.assign(n, kNone);
  if (s.frozen.empty()) s.locked.assign(n, 0);
  else s.locked = s.frozen;  // frozen vertices stay locked in every pass
}

// Is there a face walking b → a (the twin of a → b)?
bool has_halfedge(const State& s, std::uint32_t b, std::uint32_t a) {
  for (std::uint32_t i = s.adj_offset[a]; i < s.adj_offset[a + 1]; ++i) {
    const std::uint32_t* t = &s.tri[3 * s.adj_faces[i]];
    for (int k = 0; k < 3; ++k)
      if (t[k] == b && t[(k + 1) % 3] == a) return true;
  }
  return false;
}

// Every edge once (interior edges from the halfedge with a < b, boundary edges from their only
// halfedge), with its planned collapse, in face order: a parallel pass marks each face's edges
// (3 bits), a prefix sum places them, a second parallel pass plans them in place.
void plan_pass(const State& s, std::vector<std::uint64_t>& first, std::vector<Candidate>& out) {
  const std::size_t m = s.tri.size() / 3;
  reserve_huge(first, m + 1);
  first.resize(m + 1);
  parallel_for_each_index(m, [&](std::size_t f) {
    std::uint64_t mask = 0;
    if (s.face_alive[f])
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = s.tri[3 * f + k], b = s.tri[3 * f + (k + 1) % 3];
        // An edge with an endpoint off the boundary is interior, so its twin (b, a) exists and
        // counts it; only between two boundary vertices is the twin looked up.
        if (a < b || (s.boundary[a] && s.boundary[b] && !has_halfedge(s, b, a))) mask |= 1u << k;
      }
    first[f] = mask;  // the mask for now, its edges' first slot below
  });
  std::uint64_t total = 0;
  for (std::size_t f = 0; f < m; ++f) {
    const std::uint64_t mask = first[f];
    first[f] = total << 3 | mask;
    total += (mask & 1) + (mask >> 1 & 1) + (mask >> 2);
  }
  first[m] = total << 3;
  reserve_huge(out, total);
  out.resize(total);
  parallel_for_each_index(m, [&](std::size_t f) {
    std::uint64_t slot = first[f] >> 3;
    for (int k = 0; k < 3; ++k)
      if (first[f] >> k & 1) {
        Candidate& c = out[slot++];
        c = plan_collapse(s, s.tri[3 * f + k], s.tri[3 * f + (k + 1) % 3]);
        c.group = group_of(s, c);
      }
  });
}

}  // namespace

namespace decimate_detail {

bool prepare_state(State& s, const Mesh& mesh) {
  const std::vector<std::uint32_t> vertex_of = extract(mesh, s);
  build_adjacency(s);
  const bool from_property = init_features(s, mesh, vertex_of);
  init_quadrics(s);
  assign_slabs(s);
  return from_property;
}

}  // namespace decimate_detail

namespace {

// One decimation of `mesh` into `out` with the vertices flagged in `frozen` (state indices = the
// mesh's live vertices in order) never collapsed; `state_of`: each output vertex's state index.
DecimateResult decimate_once(const Mesh& mesh, const DecimateParams& params, Context& ctx, const std::vector<std::uint8_t>& frozen,
                             Mesh& out, std::vector<std::uint32_t>& state_of) {
  Timer timer;
  DecimateResult r;
  State s;
  s.params = &params;
  s.frozen = frozen;
  r.features_from_property = prepare_state(s, mesh);
  r.faces_in = s.live_faces;
  r.vertices_in = s.pos.size();
  r.target_faces = params.target_faces ? params.target_faces
                                       : static_cast<std::size_t>(std::llround(params.target_ratio * double(r.faces_in)));
  r.feature_edges_in = s.features.size();
  for (std::uint8_t c : s.vclass)
    r.corners += c == std::uint8_t(VertexClass::Corner) || c == std::uint8_t(VertexClass::LineEnd);

  std::unique_ptr<ReferenceSurface> own_reference;
  const double diagonal = bbox_diagonal(mesh);
  s.max_error = resolve_length(params.max_error, params.max_error_rel, diagonal);
  const double plane_tol = params.max_plane_distance_rel * diagonal;
  s.plane_tol2 = plane_tol * plane_tol;
  r.max_error_bound = s.max_error;
  // The mesh's target surface (what an earlier stage left), else (project_onto "reference") the job's.
  const std::shared_ptr<const ReferenceSurface> followed = surface_to_follow(mesh, ctx, params.project_onto == "reference");
  if (s.max_error > 0 || followed) {
    s.reference = followed.get();
    if (!s.reference) {
      std::vector<double> flat(3 * s.pos.size());
      for (std::size_t v = 0; v < s.pos.size(); ++v)
        for (int k = 0; k < 3; ++k) flat[3 * v + k] = s.pos[v][k];
      own_reference = std::make_unique<ReferenceSurface>(std::move(flat), s.tri);
      s.reference = own_reference.get();
    }
  }
  if (s.max_error > 0) init_error_bound(s);

  const double setup_s = timer.lap_s();
  double plan_s = 0, commit_s = 0;
  std::vector<std::uint64_t> first_edge;
  std::vector<Candidate> cand;
  Ranking ranking;
  while (s.live_faces > r.target_faces && r.passes < std::size_t(params.max_passes)) {
    ctx.check_cancel();
    timer.lap_s();
    if (r.passes > 0) build_adjacency(s);
    mark_slab_cuts(s, r.passes, r.target_faces);
    plan_pass(s, first_edge, cand);
    rank(cand, (s.live_faces - r.target_faces + 1) / 2, ranking);
    plan_s += timer.lap_s();
    const std::size_t done = run_pass(s, cand, ranking, r.target_faces, r);
    commit_s += timer.lap_s();
    ++r.passes;
    r.collapses += done;
    // The passes are the first 90% of an attempt, the output the rest.
    ctx.progress("decimate", 0.9 * double(r.faces_in - s.live_faces) / double(std::max<std::size_t>(1, r.faces_in - r.target_faces)));
    if (done == 0) break;
  }
  ctx.check_cancel();

  timer.lap_s();
  out = rebuild_decimated(s, mesh, params.write_feature_properties, ctx, &state_of);
  const double output_s = timer.lap_s();
  r.faces_out = out.n_faces();
  r.vertices_out = out.n_vertices();
  r.reached_target = r.faces_out <= r.target_faces;
  r.feature_edges_out = s.features.size();
  if (s.reference) r.achieved_max_error = std::max(measure_forward_error(out, *s.reference), s.max_point_distance);
  r.time_s = timer.elapsed_s();
  ctx.progress("decimate", 1.0);
  ctx.log().info("decimate: {} -> {} faces ({} target) in {} passes, {} collapses ({} concurrent), {:.3f} s (setup {:.3f}, "
                 "plan {:.3f}, commit {:.3f}, output {:.3f}); refused flip {} fold {} link {} "
                 "degenerate {} normal {} error {} quality {} feature {} self-intersection {}",
                 r.faces_in, r.faces_out, r.target_faces, r.passes, r.collapses, r.concurrent_collapses, r.time_s, setup_s, plan_s, commit_s, output_s, r.refused_by_flip,
                 r.refused_by_fold, r.refused_by_link, r.refused_by_degenerate, r.refused_by_normal, r.refused_by_error,
                 r.refused_by_quality, r.refused_by_feature, r.refused_by_self_intersection);
  return r;
}

}  // namespace

DecimateResult decimate(Mesh& mesh, const DecimateParams& params, Context& ctx) {
  Timer timer;
  check_params(decimate_param_table(), params, "decimate");
  ctx.check_cancel();
  // No new self-intersection: the collapse check sees the 2-ring only, so the output is searched;
  // the vertices of faces in new crossing pairs (not both touching one of the input's own) are
  // frozen and the decimation runs again from the input, up to kMaxAttempts times.
  constexpr int kMaxAttempts = 8;
  std::vector<std::uint8_t> frozen, crossed_in;
  std::vector<std::uint32_t> state_of;
  std::size_t frozen_count = 0, undone = 0;
  DecimateResult r;
  Mesh out;
  for (int attempt = 0;; ++attempt) {
    {
      const auto [lo, hi] = attempt_share(attempt);
      const ProgressScope attempt_progress(ctx, lo, hi);
      r = decimate_once(mesh, params, ctx, frozen, out, state_of);
    }
    if (!params.check_self_intersections) break;
    const MeshCrossings x = find_mesh_crossings(out, nullptr, ctx.cancel_flag());
    ctx.check_cancel();
    r.crossings_made = 0;
    if (x.pairs == 0) break;
    if (crossed_in.empty()) {  // the input's own crossings, by state index (= live vertex order)
      crossed_in.assign(mesh.n_vertices(), 0);
      std::vector<std::uint32_t> index(mesh.n_vertices(), 0);
      std::uint32_t next = 0;
      for (auto v : mesh.vertices()) index[static_cast<std::size_t>(v.idx())] = next++;
      for (const FaceHandle f : find_mesh_crossings(mesh, nullptr, ctx.cancel_flag()).faces)
        for (auto v : mesh.fv_range(f)) crossed_in[index[static_cast<std::size_t>(v.idx())]] = 1;
      ctx.check_cancel();
    }
    const std::vector<FaceHandle> made =
        new_crossing_faces(out, x, [&](VertexHandle v) { return crossed_in[state_of[static_cast<std::size_t>(v.idx())]] != 0; });
    r.crossings_made = made.size() / 2;
    if (made.empty() || attempt + 1 == kMaxAttempts) break;
    if (frozen.empty()) frozen.assign(mesh.n_vertices(), 0);
    for (const FaceHandle f : made)
      for (auto v : out.fv_range(f)) {
        std::uint8_t& fz = frozen[state_of[static_cast<std::size_t>(v.idx())]];
        frozen_count += !fz;
        fz = 1;
      }
    ++undone;
    ctx.log().info("decimate: {} new crossing pairs; again with {} vertices frozen", made.size() / 2, frozen_count);
  }
  r.frozen_vertices = frozen_count;
  r.attempts_undone = undone;
  mesh = std::move(out);
  r.time_s = timer.elapsed_s();
  ctx.progress("decimate", 1.0);
  return r;
}

}  // namespace meshprep
