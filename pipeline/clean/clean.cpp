// The clean stage (seed §5; Botsch & Kobbelt 2001b for the degenerate faces). Order matters:
// soup passes first, where connectivity is still free to change (weld, drop faces with a
// repeated vertex, drop duplicates, orient), then one build_mesh, which cuts whatever is still
// non-manifold, then halfedge passes (needles/caps, small components, holes, unreferenced
// vertices). No vertex moves except in collapses of needle edges (see clean_degenerate.cpp).
#include "pipeline/clean.h"

#include "pipeline/clean/passes.h"
#include "pipeline/core/error.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/timer.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace meshprep {

namespace {

double soup_bbox_diagonal(const TriangleSoup& soup) {
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::max();
    hi[a] = -std::numeric_limits<double>::max();
  }
  for (std::size_t i = 0; i < soup.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], soup.positions[i]);
    hi[i % 3] = std::max(hi[i % 3], soup.positions[i]);
  }
  if (soup.positions.empty()) return 0;
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

// Label faces by edge-connected component; returns the number of components.
std::size_t label_components(const Mesh& mesh, std::vector<int>& comp) {
  comp.assign(mesh.n_faces(), -1);
  std::vector<FaceHandle> queue;
  int next = 0;
  for (auto seed : mesh.faces()) {
    if (comp[seed.idx()] >= 0) continue;
    queue.assign(1, seed);
    comp[seed.idx()] = next;
    while (!queue.empty()) {
      const FaceHandle f = queue.back();
      queue.pop_back();
      for (auto g : mesh.ff_range(f))
        if (comp[g.idx()] < 0) {
          comp[g.idx()] = next;
          queue.push_back(g);
        }
    }
    ++next;
  }
  return static_cast<std::size_t>(next);
}

void remove_small_components(Mesh& mesh, const CleanParams& p, CleanResult& r) {
  if (p.min_component_faces == 0 && p.min_component_area_rel == 0) return;
  std::vector<int> comp;
  const std::size_t n = label_components(mesh, comp);
  std::vector<std::size_t> faces(n, 0);
  std::vector<double> area(n, 0);
  double total = 0;
  for (auto f : mesh.faces()) {
    const double a = mesh.calc_face_area(f);
    ++faces[comp[f.idx()]];
    area[comp[f.idx()]] += a;
    total += a;
  }
  std::vector<std::uint8_t> drop(n, 0);
  for (std::size_t c = 0; c < n; ++c) {
    drop[c] = faces[c] < p.min_component_faces || area[c] < p.min_component_area_rel * total;
    if (drop[c]) {
      ++r.components_removed;
      r.faces_in_removed_components += faces[c];
    }
  }
  for (auto f : mesh.faces())
    if (drop[comp[f.idx()]]) mesh.delete_face(f, false);  // vertices left isolated are counted later
}

std::size_t remove_isolated_vertices(Mesh& mesh) {
  std::size_t n = 0;
  for (auto v : mesh.vertices())
    if (mesh.is_isolated(v)) {
      mesh.delete_vertex(v, false);
      ++n;
    }
  return n;
}

void soup_passes(TriangleSoup& soup, const CleanParams& p, CleanResult& r, Context& ctx) {
  const double diag = soup_bbox_diagonal(soup);
  r.weld_tolerance_used = p.weld_tolerance > 0 ? p.weld_tolerance : p.weld_tolerance_rel * diag;
  r.vertices_welded = weld_exact(soup);
  r.vertices_welded_tolerance = clean_detail::weld_within(soup, r.weld_tolerance_used);
  r.vertices_welded += r.vertices_welded_tolerance;
  r.repeated_vertex_faces_removed = clean_detail::remove_repeated_vertex_faces(soup);
  ctx.check_cancel();
  ctx.progress("clean", 0.15);
  if (p.remove_duplicate_faces) {
    const auto d = clean_detail::remove_duplicate_faces(soup);
    r.duplicate_faces_removed = d.removed;
    r.opposite_duplicate_faces_removed = d.opposite;
  }
  if (p.orient) {
    const auto o = clean_detail::orient_faces(soup);
    r.faces_reoriented = o.faces_reoriented;
    r.components_flipped = o.components_flipped;
    r.orientation_conflicts = o.conflicts;
  }
  ctx.check_cancel();
  ctx.progress("clean", 0.3);
}

void log_result(const CleanResult& r, Context& ctx) {
  ctx.log().info(
      "clean: {} -> {} faces, {} -> {} vertices; welded {} ({} by tolerance {:.3g}); removed {} repeated-vertex, {} duplicate "
      "({} opposite) faces; degenerate {} found, {} collapses, {} flips, {} faces removed, {} remain; split {} non-manifold "
      "edges, {} vertex copies, {} isolated faces; {} faces reoriented, {} components flipped outward, {} orientation "
      "conflicts; {} components ({} removed, {} faces); {} holes filled ({} faces), {} boundary loops; {} unreferenced "
      "vertices removed; {:.3f} s",
      r.faces_in, r.faces_out, r.vertices_in, r.vertices_out, r.vertices_welded, r.vertices_welded_tolerance, r.weld_tolerance_used,
      r.repeated_vertex_faces_removed, r.duplicate_faces_removed, r.opposite_duplicate_faces_removed,
      r.degenerate_faces_found, r.needles_collapsed, r.caps_flipped, r.degenerate_faces_removed,
      r.degenerate_faces_remaining, r.nonmanifold_edges_found,
      r.nonmanifold_vertices_split, r.faces_isolated, r.faces_reoriented, r.components_flipped,
      r.orientation_conflicts, r.components, r.components_removed, r.faces_in_removed_components, r.holes_filled,
      r.hole_faces_added, r.boundary_loops, r.unreferenced_vertices_removed, r.time_s);
}

}  // namespace

CleanResult clean(Mesh& mesh, const CleanParams& params, Context& ctx) {
  check_params(clean_param_table(), params, "clean");
  ctx.check_cancel();
  const Timer timer;
  CleanResult r;
  ctx.progress("clean", 0);
  TriangleSoup soup = to_soup(mesh);
  r.faces_in = soup.triangle_count();
  r.vertices_in = soup.vertex_count();
  const double diag = soup_bbox_diagonal(soup);
  soup_passes(soup, params, r, ctx);

  BuildStats stats;
  Mesh out = build_mesh(soup, &stats);
  soup = TriangleSoup();
  r.nonmanifold_edges_found = stats.nonmanifold_edges;
  r.nonmanifold_vertices_split = stats.vertices_split;
  r.faces_isolated = stats.faces_isolated;
  ctx.check_cancel();
  ctx.progress("clean", 0.45);

  if (params.remove_degenerate_faces) {
    const auto d = clean_detail::remove_degenerate_faces(out, params, params.degenerate_max_change_rel * diag, ctx);
    r.degenerate_faces_found = d.found;
    r.degenerate_faces_removed = d.faces_removed;
    r.needles_collapsed = d.collapses;
    r.caps_flipped = d.flips;
    r.degenerate_faces_remaining = d.remaining;
    r.degenerate_vertices_frozen = d.frozen_vertices;
    r.degenerate_attempts_undone = d.attempts_undone;
    r.degenerate_crossings_made = d.crossings_made;
    r.degenerate_vertices_frozen_for_distance = d.frozen_for_distance;
    r.degenerate_faces_beyond_bound = d.faces_beyond_bound;
    r.degenerate_max_distance = d.max_distance;
  } else {
    r.degenerate_faces_found = r.degenerate_faces_remaining =
        clean_detail::count_degenerate_faces(out, params.degenerate_angle_deg);
  }
  ctx.check_cancel();
  ctx.progress("clean", 0.7);

  remove_small_components(out, params, r);
  out.garbage_collection();
  if (params.fill_holes) {
    const auto h = clean_detail::fill_holes(out, params.max_hole_edges);
    r.holes_filled = h.filled;
    r.hole_faces_added = h.faces_added;
    r.holes_left_open = h.left_open;
  }
  ctx.check_cancel();
  ctx.progress("clean", 0.9);

  r.unreferenced_vertices_removed = remove_isolated_vertices(out);
  out.garbage_collection();
  out.update_face_normals();
  std::vector<int> comp;
  r.components = label_components(out, comp);
  r.boundary_loops = clean_detail::count_boundary_loops(out);
  r.faces_out = out.n_faces();
  r.vertices_out = out.n_vertices();
  mesh = std::move(out);
  r.time_s = timer.elapsed_s();
  ctx.progress("clean", 1);
  log_result(r, ctx);
  return r;
}

}  // namespace meshprep
