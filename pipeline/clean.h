// The `clean` stage: turn a dirty triangle mesh (STL-style unwelded, double-sided, non-manifold,
// with slivers) into a consistently oriented, manifold mesh, changing the geometry as little as
// possible, and report every change by count. See clean.cpp for the order of the passes.
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"
#include "pipeline/core/results.h"

#include <cstddef>

namespace meshprep {

// Ranges, units and docs: clean_param_table() (the one declaration; defaults are the initialisers).
struct CleanParams {
  // Absolute weld distance in input units; 0 = use weld_tolerance_rel.
  double weld_tolerance = 0;
  // Weld distance as a fraction of the bbox diagonal, used when weld_tolerance == 0; 0 welds only
  // bit-identical points (always done).
  double weld_tolerance_rel = 1e-6;
  // Remove faces with the same three vertices as an earlier face, in either orientation (the first
  // is kept).
  bool remove_duplicate_faces = true;
  // Remove degenerate faces by needle collapses and cap flips (Botsch & Kobbelt 2001b).
  bool remove_degenerate_faces = true;
  // A face is degenerate when its smallest angle is below this (zero-area faces and faces with a
  // zero-length edge always are), in degrees.
  double degenerate_angle_deg = 0.5;
  // Largest geometric change a degenerate-face repair may make, as a fraction of the bbox diagonal:
  // for a collapse, the distance of the kept position from the planes of the faces around the moved
  // vertex (capped by the edge length); for a cap flip, the distance of the obtuse vertex from the
  // neighbour's plane. Coplanar repairs are free; curved long thin CAD strips are kept.
  double degenerate_max_change_rel = 1e-3;
  // Passes over all faces in the degenerate repair (stops earlier when a pass changes nothing).
  int degenerate_max_passes = 10;
  // Orient faces consistently per component (flipping the fewest faces), closed components outward
  // (positive signed volume).
  bool orient = true;
  // Drop connected components with fewer faces than this.
  std::size_t min_component_faces = 0;
  // Drop components whose area is below this fraction of the total area.
  double min_component_area_rel = 0;
  // Fill boundary loops of at most max_hole_edges edges (ear clipping, best min-angle ear first).
  bool fill_holes = false;
  // Largest boundary loop filled, in edges.
  std::size_t max_hole_edges = 100;
};

// Names, units, ranges and docs of CleanParams' fields (clean/params.cpp).
const ParamTable<CleanParams>& clean_param_table();

struct CleanResult {
  std::size_t faces_in = 0, faces_out = 0;
  std::size_t vertices_in = 0, vertices_out = 0;
  std::size_t vertices_welded = 0;
  std::size_t vertices_welded_tolerance = 0;
  std::size_t repeated_vertex_faces_removed = 0;
  std::size_t duplicate_faces_removed = 0;
  std::size_t opposite_duplicate_faces_removed = 0;
  std::size_t degenerate_faces_found = 0;
  std::size_t degenerate_faces_removed = 0;
  std::size_t needles_collapsed = 0;
  std::size_t caps_flipped = 0;
  std::size_t degenerate_faces_remaining = 0;
  std::size_t degenerate_vertices_frozen = 0;
  std::size_t degenerate_attempts_undone = 0;
  std::size_t degenerate_crossings_made = 0;
  std::size_t degenerate_vertices_frozen_for_distance = 0;
  std::size_t degenerate_faces_beyond_bound = 0;
  double degenerate_max_distance = 0;
  std::size_t nonmanifold_edges_found = 0;
  std::size_t nonmanifold_vertices_split = 0;
  std::size_t faces_isolated = 0;
  std::size_t faces_reoriented = 0;
  std::size_t orientation_conflicts = 0;
  std::size_t components = 0;
  std::size_t components_flipped = 0;
  std::size_t components_removed = 0;
  std::size_t faces_in_removed_components = 0;
  std::size_t holes_filled = 0;
  std::size_t hole_faces_added = 0;
  std::size_t holes_left_open = 0;
  std::size_t boundary_loops = 0;
  std::size_t unreferenced_vertices_removed = 0;
  double weld_tolerance_used = 0;
  double time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("faces_in", faces_in, "", "faces before the stage");
    v("faces_out", faces_out, "", "faces after the stage");
    v("vertices_in", vertices_in, "", "vertices before the stage");
    v("vertices_out", vertices_out, "", "vertices after the stage");
    v("vertices_welded", vertices_welded, "", "vertices merged into another (exact + tolerance)");
    v("vertices_welded_tolerance", vertices_welded_tolerance, "", "of those: merged by the tolerance weld (not bit-identical)");
    v("repeated_vertex_faces_removed", repeated_vertex_faces_removed, "", "faces with a repeated vertex (input or after welding)");
    v("duplicate_faces_removed", duplicate_faces_removed, "", "all removed duplicates, either orientation");
    v("opposite_duplicate_faces_removed", opposite_duplicate_faces_removed, "", "of those: same triangle with opposite orientation");
    v("degenerate_faces_found", degenerate_faces_found, "", "degenerate faces before the repair");
    v("degenerate_faces_removed", degenerate_faces_removed, "", "faces deleted by needle collapses");
    v("needles_collapsed", needles_collapsed, "", "edge collapses done");
    v("caps_flipped", caps_flipped, "", "edge flips done");
    v("degenerate_faces_remaining", degenerate_faces_remaining, "", "degenerate faces no allowed operation could fix");
    v("degenerate_vertices_frozen", degenerate_vertices_frozen, "", "vertices the repair leaves alone because a repair there made the surface cross itself or move past degenerate_max_change_rel");
    v("degenerate_attempts_undone", degenerate_attempts_undone, "", "repairs of the whole mesh undone because they made a crossing or moved the surface past the bound (then run again with those vertices frozen)");
    v("degenerate_crossings_made", degenerate_crossings_made, "", "self-intersecting pairs with a repaired face in the kept repair (0 unless every attempt made some)");
    v("degenerate_vertices_frozen_for_distance", degenerate_vertices_frozen_for_distance, "", "of degenerate_vertices_frozen: those frozen because the repairs there together moved the surface past the bound");
    v("degenerate_faces_beyond_bound", degenerate_faces_beyond_bound, "", "faces of the kept repair (output and input side) farther than the bound from the other side (0 unless every attempt had some)");
    v("degenerate_max_distance", degenerate_max_distance, "input units", "largest distance between the repaired and the unrepaired surface, measured on the changed faces both ways (capped at twice the bound)");
    v("nonmanifold_edges_found", nonmanifold_edges_found, "", "edges with > 2 faces or 2 faces walking it the same way");
    v("nonmanifold_vertices_split", nonmanifold_vertices_split, "", "extra vertex copies made when building the mesh");
    v("faces_isolated", faces_isolated, "", "faces that needed their own vertices to be added");
    v("faces_reoriented", faces_reoriented, "", "faces whose orientation was reversed (net)");
    v("orientation_conflicts", orientation_conflicts, "", "edges left cut because the component is non-orientable");
    v("components", components, "", "components in the output");
    v("components_flipped", components_flipped, "", "closed components turned outward as a whole");
    v("components_removed", components_removed, "", "components dropped by min_component_faces / min_component_area_rel");
    v("faces_in_removed_components", faces_in_removed_components, "", "faces of the dropped components");
    v("holes_filled", holes_filled, "", "boundary loops filled");
    v("hole_faces_added", hole_faces_added, "", "faces added by hole filling");
    v("holes_left_open", holes_left_open, "", "boundary loops longer than max_hole_edges or not fillable");
    v("boundary_loops", boundary_loops, "", "boundary loops in the output");
    v("unreferenced_vertices_removed", unreferenced_vertices_removed, "", "vertices no face used, removed");
    v("weld_tolerance_used", weld_tolerance_used, "input units", "absolute weld distance applied");
    v("time_s", time_s, "s", "wall time of the stage");
  }
};

// Clean `mesh` in place. Face regions are kept on every face (new hole faces take the region of
// an adjacent face); other mesh properties are not carried over (clean is a first stage).
// Throws Error(InvalidJob) for out-of-range params, Cancelled when ctx is cancelled.
CleanResult clean(Mesh& mesh, const CleanParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
CleanResult clean(Mesh& mesh, const CleanParams& params = {});

}  // namespace meshprep
