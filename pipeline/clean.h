// The `clean` stage: turn a dirty triangle mesh (STL-style unwelded, double-sided, non-manifold,
// with slivers) into a consistently oriented, manifold mesh, changing the geometry as little as
// possible, and report every change by count. See clean.cpp for the order of the passes.
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"

#include <cstddef>

namespace meshprep {

struct CleanParams {
  // Absolute weld distance in input units; 0 = use weld_tolerance_rel. Default 0, range >= 0.
  double weld_tolerance = 0;
  // Weld distance as a fraction of the bbox diagonal, used when weld_tolerance == 0; 0 welds only
  // bit-identical points (always done). Default 1e-6, range [0, 0.1].
  double weld_tolerance_rel = 1e-6;
  // Remove faces with the same three vertices as an earlier face, in either orientation (the
  // first is kept). Default true.
  bool remove_duplicate_faces = true;
  // Remove degenerate faces by needle collapses and cap flips (Botsch & Kobbelt 2001b). Default true.
  bool remove_degenerate_faces = true;
  // A face is degenerate when its smallest angle is below this (zero-area faces and faces with a
  // zero-length edge always are), in degrees. Default 0.5, range [0, 30].
  double degenerate_angle_deg = 0.5;
  // Largest geometric change a degenerate-face repair may make, as a fraction of the bbox
  // diagonal: for a collapse, the distance of the kept position from the planes of the faces
  // around the moved vertex (capped by the edge length); for a cap flip, the distance of the
  // obtuse vertex from the neighbour's plane. Coplanar repairs are free; curved long thin CAD
  // strips are kept. Default 1e-3, range [0, 1].
  double degenerate_max_change_rel = 1e-3;
  // Passes over all faces in the degenerate repair (stops earlier when a pass changes nothing).
  // Default 10, range [1, 1000].
  int degenerate_max_passes = 10;
  // Orient faces consistently per component (flipping the fewest faces), closed components
  // outward (positive signed volume). Default true.
  bool orient = true;
  // Drop connected components with fewer faces than this. Default 0 (keep all), range >= 0.
  std::size_t min_component_faces = 0;
  // Drop components whose area is below this fraction of the total area. Default 0, range [0, 1].
  double min_component_area_rel = 0;
  // Fill boundary loops of at most max_hole_edges edges (ear clipping, best min-angle ear first).
  // Default false.
  bool fill_holes = false;
  // Largest boundary loop filled, in edges. Default 100, range >= 3.
  std::size_t max_hole_edges = 100;
};

// Names, units, ranges and docs of CleanParams' fields (clean/params.cpp).
const ParamTable<CleanParams>& clean_param_table();

struct CleanResult {
  std::size_t faces_in = 0, faces_out = 0;
  std::size_t vertices_in = 0, vertices_out = 0;
  std::size_t vertices_welded = 0;                   // vertices merged into another (exact + tolerance)
  std::size_t vertices_welded_tolerance = 0;         // of those: merged by the tolerance weld (not bit-identical)
  std::size_t repeated_vertex_faces_removed = 0;     // faces with a repeated vertex (input or after welding)
  std::size_t duplicate_faces_removed = 0;           // all removed duplicates, either orientation
  std::size_t opposite_duplicate_faces_removed = 0;  // of those: same triangle with opposite orientation
  std::size_t degenerate_faces_found = 0;            // degenerate faces before the repair
  std::size_t degenerate_faces_removed = 0;          // faces deleted by needle collapses
  std::size_t needles_collapsed = 0;                 // edge collapses done
  std::size_t caps_flipped = 0;                      // edge flips done
  std::size_t degenerate_faces_remaining = 0;        // degenerate faces no allowed operation could fix
  std::size_t nonmanifold_edges_found = 0;           // edges with > 2 faces or 2 faces walking it the same way
  std::size_t nonmanifold_vertices_split = 0;        // extra vertex copies made when building the mesh
  std::size_t faces_isolated = 0;                    // faces that needed their own vertices to be added
  std::size_t faces_reoriented = 0;                  // faces whose orientation was reversed (net)
  std::size_t orientation_conflicts = 0;             // edges left cut because the component is non-orientable
  std::size_t components = 0;                        // components in the output
  std::size_t components_flipped = 0;                // closed components turned outward as a whole
  std::size_t components_removed = 0;
  std::size_t faces_in_removed_components = 0;
  std::size_t holes_filled = 0;
  std::size_t hole_faces_added = 0;
  std::size_t holes_left_open = 0;                   // boundary loops longer than max_hole_edges or not fillable
  std::size_t boundary_loops = 0;                    // boundary loops in the output
  std::size_t unreferenced_vertices_removed = 0;
  double weld_tolerance_used = 0;                    // absolute weld distance applied, input units
  double time_s = 0;
};

// Clean `mesh` in place. Face regions are kept on every face (new hole faces take the region of
// an adjacent face); other mesh properties are not carried over (clean is a first stage).
// Throws Error(InvalidJob) for out-of-range params, Cancelled when ctx is cancelled.
CleanResult clean(Mesh& mesh, const CleanParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
CleanResult clean(Mesh& mesh, const CleanParams& params = {});

}  // namespace meshprep
