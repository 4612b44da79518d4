// The `decimate` stage: quadric-error edge collapse (Garland & Heckbert 1997) that keeps sharp
// features (Kobbelt et al. 1998: constraint planes along feature and boundary edges; feature
// vertices move only along their own line, corners never), enforces a distance bound to the
// reference surface, and refuses every collapse that would flip, degenerate, pinch (link
// condition) or self-intersect. Collapses run in passes over independent vertex sets ranked by a
// counting sort of their error (as meshoptimizer's simplifier), on flat arrays, in four spatial
// slabs at once (the output does not depend on the thread count).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"
#include "pipeline/core/results.h"

#include <cstddef>

namespace meshprep {

// Ranges, units and docs: decimate_param_table() (the one declaration; defaults are the initialisers).
struct DecimateParams {
  // Stop at this many faces; 0 = use target_ratio.
  std::size_t target_faces = 0;
  // Target as a fraction of the input face count, used when target_faces == 0.
  double target_ratio = 0.1;
  // Enforced bound on the two-sided distance to the reference surface (the mesh's target surface
  // when a stage left one, else the input, or ctx.reference() with project_onto "reference"), in
  // input units; 0 = no bound (then max_error_rel decides).
  double max_error = 0;
  // The same bound as a fraction of the input's bbox diagonal, used when max_error == 0; 0 = none.
  double max_error_rel = 0;
  // The surface the bound (and achieved_max_error) is measured against when the mesh carries no
  // target surface: "input" (this stage's input) or "reference" (the job's reference).
  std::string project_onto = "input";
  // Refuse a collapse whose kept vertex lies farther than this fraction of the bbox diagonal from
  // the planes of the faces merged into it, as their area-weighted RMS (the quadric's own distance
  // estimate: no reference surface, no cost). Stops a face-count target from flattening a crease
  // the feature angle did not mark (the Ahmed body's 25° slant at 10%: 6.3% of the diagonal without
  // it). Counted as refused_by_error. 0 = off.
  double max_plane_distance_rel = 0.01;
  // Refuse a collapse that turns the normal of any face of the new fan by more than this from the
  // same face's normal before the collapse, in degrees; 0 = only flips (> 90°) are refused. Turns
  // under 90° add up over collapses: at 0, decimating CAD parts to 10% left faces facing away from
  // the surface (rocker-arm 5, the thin-walled abc8 lid 44 with 4.4% of the diagonal; at 45: 0, and
  // 41 with 2.4%), the other shared parts unchanged.
  double max_normal_deviation_deg = 45;
  // Refuse a collapse after which two neighbouring faces of the new fan meet at a dihedral angle
  // (between their normals, 0 = flat) above this, in degrees, unless two neighbouring faces of the
  // fan already met at one as sharp before; 0 = off. Stops fins: every face turning by under 90°
  // does not keep two neighbours from closing onto each other.
  double max_fold_angle_deg = 150;
  // Refuse a collapse producing a face of quality 4√3·area / (sum of squared edge lengths) below
  // this (1 = equilateral), unless that face was already worse before.
  double min_triangle_quality = 0;
  // Refuse a collapse producing a face of aspect ratio (longest edge / (2√3·inradius)) above this,
  // unless that face was already worse before.
  double max_aspect_ratio = 0;
  // Smallest interior angle a face of a new fan may have, in degrees; a collapse making a face
  // thinner than this is refused unless a face around its edge was already as thin (CAD
  // tessellations are full of sub-degree slivers; refusing every collapse near one froze the
  // DeFillet wheel part at 2.9% of the diagonal). The output's smallest angle is thus never below
  // min(input's, this), less a 0.05% slack.
  double degenerate_angle_deg = 1;
  // Feature edges by dihedral angle (angle between face normals, 0 = flat) when the mesh has no
  // "e:feature" property, in degrees. Boundary edges and region borders are features always.
  double feature_angle_deg = 30;
  // A vertex on two feature edges that turn by more than this is a corner (never moves); used when
  // the mesh has no "v:class" property, in degrees. 50, not features' 60: here a corner is a
  // vertex that never moves, and at 60 the rocker-arm at 10% ends 5.99e-3 of the diagonal off,
  // past OpenMesh's 5.8e-3 (decimate_test CadPartsMatchOpenMeshDistance).
  double corner_angle_deg = 50;
  // true: feature edges never collapse; false: they collapse only along their own line (the kept
  // vertex is one of the two endpoints, so the line's vertices stay input line vertices; a line's
  // end may move in along it, a corner never moves).
  bool lock_features = false;
  // Refuse collapses whose new fan would cross a face of the surrounding 2-ring, and search the
  // output: where it crosses itself beyond the 2-ring (and not at the input's own crossings), the
  // vertices of those faces are frozen and the decimation runs again from the input (up to 8
  // times).
  bool check_self_intersections = true;
  // Weight of the constraint planes along feature and boundary edges, relative to the area weight
  // of face planes (both scale as length² · distance²).
  double feature_plane_weight = 1;
  // Upper bound on collapse passes.
  int max_passes = 500;
  // Write "e:feature", "e:feature_line" (when the input had it) and "v:class" on the output.
  bool write_feature_properties = true;
};

// Names, units, ranges and docs of DecimateParams' fields (decimate/params.cpp).
const ParamTable<DecimateParams>& decimate_param_table();

struct DecimateResult {
  std::size_t faces_in = 0, faces_out = 0;
  std::size_t vertices_in = 0, vertices_out = 0;
  std::size_t target_faces = 0;
  bool reached_target = false;
  std::size_t collapses = 0;
  std::size_t passes = 0;
  std::size_t concurrent_collapses = 0;
  std::size_t feature_edges_in = 0, feature_edges_out = 0;
  std::size_t corners = 0;
  bool features_from_property = false;
  std::size_t refused_by_flip = 0;
  std::size_t refused_by_fold = 0;
  std::size_t refused_by_link = 0;
  std::size_t refused_by_degenerate = 0;
  std::size_t refused_by_normal = 0;
  std::size_t refused_by_error = 0;
  std::size_t refused_by_quality = 0;
  std::size_t refused_by_feature = 0;
  std::size_t refused_by_self_intersection = 0;
  std::size_t crossings_made = 0;     // new crossing pairs of the output (0 unless every attempt made some)
  std::size_t attempts_undone = 0;    // decimations undone because their output crossed itself
  std::size_t frozen_vertices = 0;    // vertices never collapsed because a collapse there made a crossing
  double max_quadric_error = 0;
  double max_error_bound = 0;
  double achieved_max_error = -1;
  double time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("faces_in", faces_in, "", "faces before the stage");
    v("faces_out", faces_out, "", "faces after the stage");
    v("vertices_in", vertices_in, "", "vertices before the stage");
    v("vertices_out", vertices_out, "", "vertices after the stage");
    v("target_faces", target_faces, "", "the face count aimed at");
    v("reached_target", reached_target, "", "faces_out <= target_faces");
    v("collapses", collapses, "", "edge collapses done");
    v("passes", passes, "", "ranked passes over independent sets");
    v("concurrent_collapses", concurrent_collapses, "", "of the collapses, those done by the slab workers in parallel (the rest near slab cuts, on feature lines or near the target)");
    v("feature_edges_in", feature_edges_in, "", "feature edges of the input");
    v("feature_edges_out", feature_edges_out, "", "feature edges of the output");
    v("corners", corners, "", "corner (never moved) + line-end vertices of the input");
    v("features_from_property", features_from_property, "", "true when the mesh's \"e:feature\" decided");
    v("refused_by_flip", refused_by_flip, "", "a face normal would turn by more than 90°");
    v("refused_by_fold", refused_by_fold, "", "two neighbouring new faces beyond max_fold_angle_deg");
    v("refused_by_link", refused_by_link, "", "link condition (would be non-manifold) or duplicate face");
    v("refused_by_degenerate", refused_by_degenerate, "", "a face would fall under degenerate_angle_deg (and its neighbours)");
    v("refused_by_normal", refused_by_normal, "", "beyond max_normal_deviation_deg");
    v("refused_by_error", refused_by_error, "", "the distance bound would be exceeded");
    v("refused_by_quality", refused_by_quality, "", "min_triangle_quality / max_aspect_ratio");
    v("refused_by_feature", refused_by_feature, "", "locked feature, corner, or an edge across two feature lines");
    v("refused_by_self_intersection", refused_by_self_intersection, "", "new faces would cross the surrounding 2-ring");
    v("crossings_made", crossings_made, "", "self-intersecting pairs of the output not both at one of the input's own (0 unless every attempt made some)");
    v("attempts_undone", attempts_undone, "", "decimations undone because the output crossed itself beyond the 2-ring (run again with those vertices frozen)");
    v("frozen_vertices", frozen_vertices, "", "vertices never collapsed because a collapse there made the output cross itself");
    v("max_quadric_error", max_quadric_error, "", "largest quadric error of a done collapse (area · length²)");
    v("max_error_bound", max_error_bound, "input units", "the enforced absolute distance bound (0 = none)");
    v("achieved_max_error", null_if_negative(achieved_max_error), "input units", "largest distance measured from the output (vertices, edge midpoints, centroids) to the reference, and with a bound also from every input vertex and face sample to the output; null when there was neither a reference nor a bound");
    v("time_s", time_s, "s", "wall time of the stage");
  }
};

// Decimates `mesh` in place. Throws Error(InvalidJob) on out-of-range params,
// Error(InvalidInput) on a mesh that is not a triangle mesh, Cancelled when ctx is cancelled
// (the mesh is then unchanged).
DecimateResult decimate(Mesh& mesh, const DecimateParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
DecimateResult decimate(Mesh& mesh, const DecimateParams& params = {});

}  // namespace meshprep
