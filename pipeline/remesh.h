// The `remesh` stage: feature-sensitive isotropic (or curvature-adaptive) remeshing after Botsch &
// Kobbelt 2004: split edges longer than 4/3 L, collapse edges shorter than 4/5 L, flip towards
// valence 6 (4 on the boundary), tangential area-weighted relaxation and projection back to the
// reference surface. Feature edges (e:feature, else detected by dihedral angle) are kept: their
// vertices slide only along the input's feature polylines, corners never move, feature edges are
// never flipped and collapse only along their own line; boundaries and region borders are
// features always. Optionally, chamfered (aliased) sharp edges — a marching-cubes box whose edges
// are cut into bands of in-between normals — are recovered first (Vorsatz et al. 2001, Kobbelt et
// al. 2001's extended marching cubes feature point): band vertices move to the intersection of the
// adjacent tangent planes, edges are flipped along the new line, and the features are re-detected
// on the recovered mesh, which becomes the projection target (a recovery that leaves a fold is
// undone). The projection reference is the mesh's target surface when a stage left one
// (resample_blends: the surface it resampled, or the new shape of a profile replacement), else
// the stage's own input; the job's reference only with project_onto "reference".
// Resampled blends (f:blend > 0, from resample_blends) are kept exactly: their faces are
// never split, flipped or collapsed, their vertices never move, and the sizes next to them are
// their strip's own edge lengths, graded (gradation) into the surroundings. Guarantees: manifold output with the input's topology (link condition on every
// collapse), no flipped faces (every operation checks the normals of the faces it changes, and a
// relaxation step that would flip a face is undone for that face's vertices); no operation
// creates a face under 1° (collapses, flips) or 0.05° (relaxation) unless it replaces a worse one.
// Narrow strips between feature lines (chamfers, fillet run-outs under a quarter of the size)
// are folded onto one line and corners closer than that merged (feature_gap_ratio), so the
// surface may move by up to that gap there. The projection is a local walk from the last face
// (remesh/project.cpp), Embree's closest point unless the reference comes back within 5% of a
// face's smallest altitude of the walk's answer, and only onto faces facing the vertex's way (the
// other wall of a thin plate or a crack is no target). Self-intersections: after the rounds the
// output is searched for crossing pairs; where sheets lie closer than the chords of L sag, the
// sizes at the crossing faces are halved and the rounds run again while the count falls
// (untangle_rounds; remesh/untangle.cpp). Not guaranteed: no crossing where halving down to L/64
// does not remove it (the report's crossings_left).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"
#include "pipeline/core/results.h"

#include <cstddef>

namespace meshprep {

// Ranges, units and docs: remesh_param_table() (the one declaration; defaults are the initialisers).
struct RemeshParams {
  // Target edge length in input units; 0 = use target_edge_length_rel. In adaptive mode this is the
  // upper size bound unless max_edge_length(_rel) is given.
  double target_edge_length = 0;
  // Target edge length as a fraction of the input's bbox diagonal, used when target_edge_length ==
  // 0.
  double target_edge_length_rel = 0.01;
  // Curvature-adaptive sizes: L = 2·sqrt(2·err·r − err²) per vertex (the chord of a circle of
  // radius r = 1/|kmax| whose sagitta is err), clamped to [min, max] and graded.
  bool adaptive = false;
  // Smallest adaptive (or feature-sized) edge length (input units); 0 = use min_edge_length_rel.
  double min_edge_length = 0;
  // Same as a fraction of the bbox diagonal.
  double min_edge_length_rel = 0.002;
  // Largest adaptive edge length (input units); 0 = use max_edge_length_rel, and when that is 0
  // too, the target edge length.
  double max_edge_length = 0;
  // Same as a fraction of the bbox diagonal; 0 = the target edge length.
  double max_edge_length_rel = 0;
  // Chordal deviation bound err of the adaptive sizes (input units); 0 = use
  // approximation_error_rel.
  double approximation_error = 0;
  // Same as a fraction of the bbox diagonal.
  double approximation_error_rel = 0.001;
  // Size gradation (as MMG's hgrad): the sizes of neighbouring vertices a, b satisfy L(b) <= L(a) +
  // (gradation − 1)·|ab|. Adaptive mode and feature sizing.
  double gradation = 1.5;
  // Cap the sizes on a feature line by its length (between corners / line ends; a third of it for a
  // closed line), floored at the min edge length, and grade them (gradation) into the surroundings,
  // so short CAD lines and small holes are not spanned by slivers.
  bool feature_sizing = false;
  // Narrow strips: two near-parallel dihedral feature lines closer than the local size (a chamfer
  // or a fillet run-out) give slivers of about atan(2·gap/size) across. Closer than this × the
  // size, the weaker line (smaller dihedral angle) is released and the strip folds onto the other,
  // moving the surface by at most the gap; wider strips get sizes of 1.5 × the gap (graded, not
  // under the min edge length). Two fixed vertices (corners, line ends) closer than this × the size
  // are merged (a line end into a corner). 0 leaves strips and fixed vertices alone.
  double feature_gap_ratio = 0.25;
  // Split / collapse / flip / relax rounds.
  int iterations = 10;
  // Feature edges by dihedral angle (deg, 0 = flat) when the mesh has no "e:feature" property (and
  // after a feature recovery).
  double feature_angle_deg = 30;
  // A vertex where a feature line turns by more than this is a corner (deg); used with
  // feature_angle_deg.
  double corner_angle_deg = 60;
  // Recover chamfered sharp edges before remeshing (see the header comment). Off by default: the
  // bands it recovers are aliasing only on sampled surfaces (marching cubes or tetrahedra from
  // another tool); on a CAD tessellation a designed chamfer or a one-segment fillet looks the
  // same, and recovering it changes the shape (abc3: the surface moved by 1.2e-2 of the diagonal,
  // flange by 2.6e-3, against 6e-4 and 1.1e-3 without). Turn it on for aliased input.
  bool recover_features = false;
  // Two flat normal clusters in a face's 2-ring form a chamfered sharp edge when they differ by at
  // least this (deg).
  double recovery_edge_angle_deg = 40;
  // Face normals within this of a cluster's seed join the cluster (deg); a cluster counts as a
  // plane only when flat: all its normals within 2° of their mean, its centroids within 1% of the
  // mean edge length of the mean plane.
  double recovery_cluster_angle_deg = 8;
  // A band face gets its feature point only when that is within this many local mean edge lengths
  // of its centroid (a chamfer of a sampled sharp edge is about one sample wide: 0.25-0.6 on
  // marching-tetrahedra boxes; a CAD face between three planes on fandisk is 0.9 away).
  double recovery_max_move = 0.75;
  // After the rounds, faces with an angle under this (deg) that touch no corner or line end are
  // polished: edge flips and moves of their smooth vertices to the angle-optimal point of the fan
  // (projected), each only when it raises the smallest angle. 0 = no polish.
  double polish_angle_deg = 30;
  // Project the vertices back to the reference surface after each relaxation.
  bool project = true;
  // What to project onto (and measure max_distance against) when the mesh carries no target
  // surface: "input" (this stage's input mesh) or "reference" (the job's reference, e.g. a
  // finer original; remeshing onto a ground truth hides what earlier stages did).
  std::string project_onto = "input";
  // Tangential relaxation step (1 = move to the area-weighted centroid).
  double relaxation = 1;
  // After the rounds and the polish, faces of self-intersecting pairs (two sheets closer than the
  // chords sag, as thin walls and blades) get half their size, with their neighbours, and the
  // rounds run twice more; repeated while the count of pairs falls, up to untangle_rounds times
  // (a round that does not lower it is undone). 0 = no search.
  int untangle_rounds = 5;
};

// Names, units, ranges and docs of RemeshParams' fields (remesh/params.cpp).
const ParamTable<RemeshParams>& remesh_param_table();

struct RemeshResult {
  std::size_t faces_in = 0, faces_out = 0;
  std::size_t vertices_in = 0, vertices_out = 0;
  double target_edge_length = 0;
  double min_size = 0, max_size = 0;
  std::size_t splits = 0, collapses = 0, flips = 0;
  std::size_t relax_reverted = 0;
  int iterations = 0;
  bool features_from_property = false;
  std::size_t feature_edges_in = 0, feature_edges_out = 0;
  std::size_t corners = 0;
  std::size_t recovered_feature_vertices = 0;
  std::size_t recovered_corners = 0;
  std::size_t recovery_flips = 0;
  std::size_t recovered_feature_edges = 0;
  bool recovery_rejected = false;
  std::size_t released_feature_edges = 0;
  std::size_t merged_fixed_vertices = 0;
  std::size_t strip_sized_vertices = 0;
  std::size_t polish_operations = 0;
  std::size_t locked_faces = 0;
  std::size_t crossings_found = 0, crossings_left = 0;
  int untangle_rounds = 0;
  std::size_t untangle_shrunk_vertices = 0;
  double min_angle_deg = 0;
  double min_angle_non_corner_deg = 0;
  double valence6_share = 0;
  double max_distance = 0;
  double setup_time_s = 0, recover_time_s = 0, split_time_s = 0, collapse_time_s = 0, flip_time_s = 0, relax_time_s = 0, polish_time_s = 0, untangle_time_s = 0, time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("faces_in", faces_in, "", "faces before the stage");
    v("faces_out", faces_out, "", "faces after the stage");
    v("vertices_in", vertices_in, "", "vertices before the stage");
    v("vertices_out", vertices_out, "", "vertices after the stage");
    v("target_edge_length", target_edge_length, "input units", "absolute L used (uniform mode; the max in adaptive mode)");
    v("min_size", min_size, "input units", "smallest per-vertex size used");
    v("max_size", max_size, "input units", "largest per-vertex size used");
    v("splits", splits, "", "edge splits done");
    v("collapses", collapses, "", "edge collapses done");
    v("flips", flips, "", "edge flips done");
    v("relax_reverted", relax_reverted, "", "vertex moves undone because a face would flip");
    v("iterations", iterations, "", "rounds run");
    v("features_from_property", features_from_property, "", "the mesh's \"e:feature\" decided");
    v("feature_edges_in", feature_edges_in, "", "feature edges of the input");
    v("feature_edges_out", feature_edges_out, "", "feature edges of the output");
    v("corners", corners, "", "corner + line-end vertices (never moved)");
    v("recovered_feature_vertices", recovered_feature_vertices, "", "band vertices moved onto a plane intersection");
    v("recovered_corners", recovered_corners, "", "of those: rank-3 (corner) points");
    v("recovery_flips", recovery_flips, "", "edges flipped to align with the recovered lines");
    v("recovered_feature_edges", recovered_feature_edges, "", "feature edges after recovery (re-detected)");
    v("recovery_rejected", recovery_rejected, "", "recovery left a fold and was undone");
    v("released_feature_edges", released_feature_edges, "", "feature edges of narrow strips released (feature_gap_ratio)");
    v("merged_fixed_vertices", merged_fixed_vertices, "", "corners / line ends closer than feature_gap_ratio × size merged");
    v("strip_sized_vertices", strip_sized_vertices, "", "size caps at 1.5 × a strip's gap (strips narrower than the size)");
    v("polish_operations", polish_operations, "", "flips and vertex moves of the final angle polish");
    v("locked_faces", locked_faces, "", "faces of resampled blends (f:blend), kept as they are");
    v("crossings_found", crossings_found, "", "self-intersecting face pairs after the rounds and the polish (untangle_rounds > 0)");
    v("crossings_left", crossings_left, "", "self-intersecting face pairs of the output (after untangling; those of the input stay)");
    v("untangle_rounds", untangle_rounds, "", "untangling rounds kept (smaller sizes at crossings, two more rounds; one that did not lower the count is undone and not counted)");
    v("untangle_shrunk_vertices", untangle_shrunk_vertices, "", "vertex sizes halved by the kept untangling rounds");
    v("min_angle_deg", min_angle_deg, "deg", "smallest interior angle of the output");
    v("min_angle_non_corner_deg", min_angle_non_corner_deg, "deg", "smallest angle of faces without a corner / line end");
    v("valence6_share", valence6_share, "", "interior vertices of valence 6 / interior vertices");
    v("max_distance", max_distance, "input units", "largest distance from the output (vertices and face centroids) to the reference (the mesh's target surface when a stage left one, else the job's, else the input before recovery)");
    v("setup_time_s", setup_time_s, "s", "feature detection, sizes and the projection target");
    v("recover_time_s", recover_time_s, "s", "feature recovery");
    v("split_time_s", split_time_s, "s", "edge splits");
    v("collapse_time_s", collapse_time_s, "s", "edge collapses");
    v("flip_time_s", flip_time_s, "s", "edge flips");
    v("relax_time_s", relax_time_s, "s", "tangential relaxation and projection");
    v("polish_time_s", polish_time_s, "s", "final angle polish");
    v("untangle_time_s", untangle_time_s, "s", "crossing searches and untangling rounds");
    v("time_s", time_s, "s", "wall time of the stage");
  }
};

// Remeshes `mesh` in place; keeps f:region and writes e:feature (and e:feature_line, ids carried
// from the input when it had them) and v:class on the output. Curvature properties (v:kmin ...)
// are removed (they describe the input's vertices). Throws Error(InvalidJob) on out-of-range
// params, Error(InvalidInput) on a non-triangle mesh, Cancelled when ctx is cancelled.
RemeshResult remesh(Mesh& mesh, const RemeshParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
RemeshResult remesh(Mesh& mesh, const RemeshParams& params = {});

}  // namespace meshprep
