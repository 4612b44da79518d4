// The table of DecimateParams (pipeline/core/params.h): the one declaration of each parameter's
// JSON name, unit, range and doc.
#include "pipeline/decimate.h"

namespace meshprep {

const ParamTable<DecimateParams>& decimate_param_table() {
  using P = DecimateParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> p;
    p.count("target_faces", &P::target_faces, at_least(0), "stop at this many faces; 0 = use target_ratio")
        .number("target_ratio", &P::target_ratio, "fraction of the input faces", above_to(0, 1),
                "target when target_faces is 0")
        .number("max_error", &P::max_error, kInputUnits, at_least(0),
                "enforced bound on the distance to the reference surface; 0 = use max_error_rel")
        .number("max_error_rel", &P::max_error_rel, kDiagonalFraction, in(0, 1),
                "the same bound when max_error is 0; 0 = no bound")
        .choice("project_onto", &P::project_onto, {"input", "reference"},
                "the surface the distance bound is measured against when the mesh carries no target surface from an "
                "earlier stage: this stage's input, or the job's reference")
        .number("max_normal_deviation_deg", &P::max_normal_deviation_deg, kDegrees, in(0, 90),
                "refuse collapses that turn a face normal more than this; 0 = only flips")
        .number("max_plane_distance_rel", &P::max_plane_distance_rel, kDiagonalFraction, in(0, 1),
                "refuse collapses whose kept vertex is farther than this from the merged faces' planes (RMS); 0 = off")
        .number("max_fold_angle_deg", &P::max_fold_angle_deg, kDegrees, in(0, 180),
                "refuse collapses after which two neighbouring new faces meet at a dihedral angle above this, "
                "unless the fan had one as sharp before; 0 = off")
        .number("min_triangle_quality", &P::min_triangle_quality, "4·sqrt(3)·area/sum(l²)", in(0, 1),
                "refuse collapses making faces of lower quality; 0 = off")
        .number("max_aspect_ratio", &P::max_aspect_ratio, "", zero_or(at_least(1)),
                "refuse collapses making faces of a higher aspect ratio; 0 = off")
        .number("degenerate_angle_deg", &P::degenerate_angle_deg, kDegrees, in(0, 30),
                "smallest angle a new face may have unless one as thin was beside it (CAD slivers)")
        .number("feature_angle_deg", &P::feature_angle_deg, kDegrees, in(0, 180),
                "feature edges by dihedral angle when no features stage ran")
        .number("corner_angle_deg", &P::corner_angle_deg, kDegrees, in(0, 180), "corner angle when no features stage ran")
        .flag("lock_features", &P::lock_features,
              "feature edges never collapse; otherwise they collapse only along their own line, whose ends may "
              "move in along it")
        .flag("check_self_intersections", &P::check_self_intersections,
              "refuse collapses whose new faces cross the surrounding 2-ring, and where the output still crosses itself (not at the input's own crossings) decimate again with those vertices frozen")
        .number("feature_plane_weight", &P::feature_plane_weight, "", at_least(0),
                "weight of the constraint planes along features")
        .integer("max_passes", &P::max_passes, in(1, 100000), "upper bound on collapse passes")
        .flag("write_feature_properties", &P::write_feature_properties,
              "keep the feature flags and vertex classes on the output for later stages");
    return p;
  }();
  return t;
}

}  // namespace meshprep
