// Internal to the clean stage: the passes clean() runs, one file per group
// (clean_soup.cpp: soup-level passes, clean_degenerate.cpp: needles/caps, clean_holes.cpp).
#pragma once

#include "pipeline/clean.h"
#include "pipeline/core/soup.h"

#include <cstddef>
#include <memory>

namespace meshprep::clean_detail {

// --- soup passes (clean_soup.cpp) ---
// Union of all vertex pairs closer than `tolerance` (hash grid, 27 neighbour cells), each
// cluster kept at its lowest-index vertex. Returns the number of vertices removed.
std::size_t weld_within(TriangleSoup& soup, double tolerance);
// Drop triangles with a repeated vertex index; returns how many.
std::size_t remove_repeated_vertex_faces(TriangleSoup& soup);
struct DuplicateCounts {
  std::size_t removed = 0;   // all duplicates removed
  std::size_t opposite = 0;  // of those, opposite orientation to the kept face
};
DuplicateCounts remove_duplicate_faces(TriangleSoup& soup);
struct OrientCounts {
  std::size_t faces_reoriented = 0;
  std::size_t components_flipped = 0;
  std::size_t conflicts = 0;
};
OrientCounts orient_faces(TriangleSoup& soup);

// --- halfedge passes ---
struct DegenerateCounts {
  std::size_t found = 0, faces_removed = 0, collapses = 0, flips = 0, remaining = 0;
  std::size_t frozen_vertices = 0;  // vertices left alone because a repair there made a crossing
  std::size_t attempts_undone = 0;  // repairs of the whole mesh undone for that
  std::size_t crossings_made = 0;   // crossing pairs the kept repair still made (0 unless all attempts did)
  std::size_t frozen_for_distance = 0;  // of frozen_vertices, those frozen because a repair there went past the bound
  std::size_t faces_beyond_bound = 0;   // faces of the kept repair still farther than the bound (0 unless all attempts had some)
  double max_distance = 0;              // largest distance the kept repair moved the surface (measured, capped at twice the bound)
};
// clean_degenerate.cpp
DegenerateCounts remove_degenerate_faces(Mesh& mesh, const CleanParams& params, double max_change, Context& ctx);
std::size_t count_degenerate_faces(const Mesh& mesh, double angle_deg);

struct HoleCounts {
  std::size_t filled = 0, faces_added = 0, left_open = 0;
};
// clean_holes.cpp
HoleCounts fill_holes(Mesh& mesh, std::size_t max_hole_edges);
std::size_t count_boundary_loops(const Mesh& mesh);

}  // namespace meshprep::clean_detail
