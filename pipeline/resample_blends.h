// The `resample_blends` stage (Kobbelt & Botsch 2003 §4; Botsch & Kobbelt 2001a, made
// automatic): blends — strips where |κmin| ≪ |κmax| — are found (resample_blends/detect.h), each
// gets a fishbone (a spine along κmin, ribs in the planes normal to it, a circle fitted to every
// rib's points and normals), and its faces are replaced by the fishbone's tensor-product grid:
// every rib sampled as the same regular n-gon arc between the two rims, neighbouring ribs joined
// by quads split along one diagonal direction. Grid vertices lie exactly on the fitted circles.
// The input's rim and end vertices stay (long rim edges are split to the rib spacing first) and
// one strip of triangles stitches the grid to them; where three blends meet (vertex blends) the
// fishbones end. The grid and the fair rim stitches are marked to be kept; the other stitches are
// left to a later remesh. A blend is resampled only when its patch passes every check (the same boundary,
// the same Euler characteristic, no grid triangle turned more than 60° and no stitch triangle
// more than 90° from the fitted surface's normal); otherwise it is kept and reported as skipped
// with the reason.
// The output marks the grid faces (f:blend, kFaceBlend in core/mesh.h) and each blend's profile
// step (m:blend_steps); a later `remesh` keeps the grids as they are, remeshes the stitches with
// the rest and grades its sizes to the grids. Curvature properties are removed (they describe
// the input's vertices).
// Profile replacement (`profile`; the seed's Fig. 8) rebuilds a fillet's ribs on its neighbours'
// face planes: sharp (the planes' intersection, a new feature line), chamfer, or another radius
// (resample_blends/profile.h), carries its end chains onto the new profile and replaces the
// vertex blends its ends enclose (resample_blends/replace.h); the new shape is left on the mesh as
// its target surface (m:target_surface, resample_blends/target.h), which a later remesh or
// decimate follows instead of its own input; without a replacement the target surface is the
// stage's input (the surface the grids sample). Blends the job lists (`fishbones`)
// join the detected ones. No self-intersection is introduced: a blend whose new faces cross the
// mesh where the input did not is kept, and the stage runs again.
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/params.h"
#include "pipeline/core/results.h"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace meshprep {

// A blend the job lists (detection missed it, or it is to get another profile): the rolling
// ball's centre line and its radius. The faces at that distance from the line (within 25%) whose
// normals point away from or towards it (within 10°) form the blend (the largest such patch; automatic blends
// it overlaps give way), and its ribs are fitted on the mesh at steps along the line, the same
// way as detected ones.
struct ManualFishbone {
  std::vector<Vec3> spine;    // >= 2 points (input units); first == last: a closed spine
  double radius = 0;          // > 0 (input units)
  std::string profile;        // "" = the stage's profile, else keep / sharp / chamfer / radius
  double profile_radius = 0;  // profile "radius": the new radius (0 = the stage's profile_radius)

  // Empty when admissible, else (field, reason): one check for the job parser and the stage.
  // Bounded work: at most kMaxPoints points, a spine at most kMaxLengthRadii radii long.
  std::pair<std::string, std::string> violation() const;
  static constexpr std::size_t kMaxPoints = 10000;
  static constexpr double kMaxLengthRadii = 1e6;
  static constexpr std::size_t kMaxCount = 1000;  // fishbones per stage
};

// Ranges, units and docs: resample_blends_param_table() (the one declaration; defaults are the
// initialisers); the fishbone list is checked by ManualFishbone::violation().
struct ResampleBlendsParams {
  // Largest blend radius 1/|κmax| (input units); 0 = max_radius_rel decides.
  double max_radius = 0;
  // Largest blend radius as a fraction of the bbox diagonal, used when max_radius is 0.
  double max_radius_rel = 0.1;
  // Blends with a smaller fitted radius are kept as they are (input units; 0 = none).
  double min_radius = 0;
  // A vertex is anisotropic when |κmin| <= anisotropy · |κmax|.
  double anisotropy = 0.4;
  // Strips with fewer faces are not blends.
  std::size_t min_faces = 10;
  // A strip is split where its radii differ by more than this fraction ...
  double split_radius_rel = 0.25;
  // ... or its κmin directions by more than this angle (deg).
  double split_angle_deg = 30;
  // The size of the mesh around the blends (the following remesh's target edge length, input
  // units); 0 = size_rel decides. At this size, the fishbone has no more faces than isotropic
  // triangles of edge `size` would have on the same area.
  double size = 0;
  // The same as a fraction of the bbox diagonal.
  double size_rel = 0.01;
  // Largest angle between the normals of two neighbouring profile samples (deg): a rib's arc of
  // opening angle φ gets n >= φ / this segments.
  double max_normal_jump_deg = 10;
  // Largest ratio of rib spacing to profile step (the quads' aspect ratio).
  double max_aspect_ratio = 3;
  // Profile replacement (the seed's Fig. 8; CFD defeaturing) of fillets (open profiles):
  // "keep" resamples only; "sharp" removes the fillet, both neighbouring surfaces extended to
  // their intersection, a new feature line; "chamfer" joins the rims by a plane; "radius" joins
  // the same neighbours by a fillet of profile_radius. Vertex blends between replaced fillets
  // are replaced with them. Cylinders and tori keep their profile.
  std::string profile = "keep";
  // The new fillet radius of profile "radius" (input units; at most the fillet's own).
  double profile_radius = 0;
  // Only blends whose fitted radius lies in [replace_min_radius, replace_max_radius] get the new
  // profile (input units; replace_max_radius 0 = no upper bound); the others are resampled.
  double replace_min_radius = 0;
  double replace_max_radius = 0;
  // Sharp and chamfer replace only fillets whose neighbours turn by at most this (deg) along the
  // whole spine: a rounded end (a lobe, a plate's rounded edge) turns more, and its extended
  // walls would meet far out (a spike, not an edge). Such fillets are resampled and keep their
  // profile; the report says why.
  double replace_max_turn_deg = 120;
  // No self-intersection introduced: blends whose new faces cross the mesh where the input did
  // not are kept as they were (the output's crossing pairs counted against the input's).
  bool check_self_intersections = true;
  // Blends listed by the job (JSON "fishbones": [{"spine": [[x, y, z], ...], "radius": r, ...}]).
  std::vector<ManualFishbone> fishbones;
};

// Names, units, ranges and docs of ResampleBlendsParams' fields (resample_blends/params.cpp).
const ParamTable<ResampleBlendsParams>& resample_blends_param_table();

// One detected blend.
struct BlendReport {
  std::string kind;             // "fillet", "closed_fillet" (spine is a loop), "cylinder", "torus"
  bool resampled = false;
  std::string profile = "keep";  // the profile it got: keep, sharp, chamfer, radius
  int fishbone = -1;             // index into params.fishbones when listed by the job, else -1
  std::string skipped_because;  // empty when resampled
  std::string profile_kept_because;  // why a chosen new profile was not given (empty otherwise)
  std::size_t faces_in = 0, faces_out = 0;
  std::size_t strip_faces = 0;  // of faces_out: the grid and its fair rim stitches (kept by remesh)
  double radius = 0, radius_min = 0, radius_max = 0;  // fitted |r|: median, min, max along the spine
  double fit_rms_max = 0;
  double length = 0;            // spine length
  std::size_t ribs = 0;         // ribs of the fishbone (detected ribs when not resampled)
  std::size_t segments = 0;     // n: profile segments
  double profile_step_deg = 0;  // largest angle between neighbouring samples' normals
  double max_normal_jump_deg = 0;  // largest normal jump over the blend's interior edges (output)
  double two_spike_share = 0;   // interior edges within 0.25° of 0 or of the profile step

  template <class V>
  void fields(V&& v) const {
    v("kind", kind, "", "fillet (open spine), closed_fillet (spine is a loop), cylinder (closed profile), torus (both closed)");
    v("resampled", resampled, "", "the blend's faces were replaced by its fishbone");
    v("profile", profile, "", "the profile it got: keep (resampled as it is), sharp, chamfer or radius (profile replacement)");
    v("fishbone", fishbone, "", "index into the stage's fishbones when the job listed it, else -1 (detected)");
    v("skipped_because", skipped_because, "", "why it was kept as it was (empty when resampled)");
    v("profile_kept_because", profile_kept_because, "", "why the stage's new profile was not given to it though its radius passed the filter (empty otherwise)");
    v("faces_in", faces_in, "", "faces of the detected strip");
    v("faces_out", faces_out, "", "faces of the fishbone (faces_in when skipped)");
    v("strip_faces", strip_faces, "", "of faces_out: the grid and its fair rim stitches (angles >= 15°, within 15° of the fitted normal), which a later remesh keeps; the other stitches are remeshed");
    v("radius", radius, "input units", "median fitted radius over the ribs");
    v("radius_min", radius_min, "input units", "smallest fitted radius along the spine");
    v("radius_max", radius_max, "input units", "largest fitted radius along the spine");
    v("fit_rms_max", fit_rms_max, "input units", "largest RMS residual of a rib's circle fit");
    v("length", length, "input units", "spine length");
    v("ribs", ribs, "", "ribs of the fishbone (the detected ribs when skipped)");
    v("segments", segments, "", "profile segments n of every rib");
    v("profile_step_deg", profile_step_deg, "deg", "largest angle between neighbouring profile samples' normals");
    v("max_normal_jump_deg", max_normal_jump_deg, "deg", "largest normal jump over the blend's interior edges in the output");
    v("two_spike_share", two_spike_share, "", "share of the blend's interior edges whose normal jump is within 0.25° of 0 or of its profile step");
  }
};

struct ResampleBlendsResult {
  std::size_t faces_in = 0, faces_out = 0;
  std::size_t vertices_in = 0, vertices_out = 0;
  std::size_t blends_detected = 0, blends_resampled = 0, blends_skipped = 0;
  std::size_t rim_splits = 0;
  std::size_t profiles_replaced = 0, vertex_blends_replaced = 0;
  std::size_t crossings_made = 0, attempts = 1;
  double size = 0;
  double two_spike_share = 0;  // over the interior edges of all resampled blends
  double detect_time_s = 0, resample_time_s = 0, time_s = 0;
  std::vector<BlendReport> blends;

  template <class V>
  void fields(V&& v) const {
    v("faces_in", faces_in, "", "faces before the stage");
    v("faces_out", faces_out, "", "faces after the stage");
    v("vertices_in", vertices_in, "", "vertices before the stage");
    v("vertices_out", vertices_out, "", "vertices after the stage");
    v("blends_detected", blends_detected, "", "blend strips found");
    v("blends_resampled", blends_resampled, "", "blends replaced by their fishbone");
    v("blends_skipped", blends_skipped, "", "blends kept as they were (see blends[].skipped_because)");
    v("rim_splits", rim_splits, "", "rim edges split so the rim spacing follows the ribs");
    v("profiles_replaced", profiles_replaced, "", "resampled blends that got the new profile (profile != keep)");
    v("vertex_blends_replaced", vertex_blends_replaced, "", "vertex blends (patches enclosed by replaced fillets' ends) replaced with them");
    v("crossings_made", crossings_made, "", "crossing face pairs of the output with a face the stage made or moved, the locked grids aside (check_self_intersections; crossings the input had there count too)");
    v("attempts", attempts, "", "passes of the stage: blends that made new crossings are kept and the stage runs again (at most 3)");
    v("size", size, "input units", "the size used (size, else size_rel x bbox diagonal)");
    v("two_spike_share", two_spike_share, "", "share of the resampled blends' interior edges within 0.25° of 0 or of their profile step");
    v("detect_time_s", detect_time_s, "s", "blend detection");
    v("resample_time_s", resample_time_s, "s", "fishbones, checks and the mesh update");
    v("time_s", time_s, "s", "wall time of the stage");
    v("blends", blends, "", "every detected blend");
  }
};

// Needs the features stage with curvature first (e:feature, v:class, v:kmin/kmax/dmin/dmax);
// throws Error(InvalidInput, "resample_blends") naming what is missing, Error(InvalidJob,
// "resample_blends.<field>") on out-of-range params, Cancelled when ctx is cancelled. Keeps
// f:region, e:feature, e:feature_line and v:class.
ResampleBlendsResult resample_blends(Mesh& mesh, const ResampleBlendsParams& params, Context& ctx);
// The same with a default Context (default_context.cpp).
ResampleBlendsResult resample_blends(Mesh& mesh, const ResampleBlendsParams& params = {});

// The normal-jump figure of the resampled blends on `mesh` (f:blend, m:blend_steps): per blend
// (index = f:blend - 1) the largest jump and the two-spike share over its interior edges, and
// the share over all of them. Empty when the mesh has no f:blend.
struct BlendJumpFigure {
  std::vector<double> max_jump_deg, two_spike_share;
  std::size_t interior_edges = 0;
  double share = 0;
};
BlendJumpFigure blend_jump_figure(const Mesh& mesh, double tolerance_deg = 0.25);

}  // namespace meshprep
