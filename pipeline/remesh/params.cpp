// The table of RemeshParams (pipeline/core/params.h): the one declaration of each parameter's
// JSON name, unit, range and doc.
#include "pipeline/remesh.h"

namespace meshprep {

const ParamTable<RemeshParams>& remesh_param_table() {
  using P = RemeshParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> p;
    p.number("target_edge_length", &P::target_edge_length, kInputUnits, at_least(0),
             "target edge length; 0 = use target_edge_length_rel")
        .number("target_edge_length_rel", &P::target_edge_length_rel, kDiagonalFraction, above_to(0, 1),
                "target edge length when target_edge_length is 0")
        .flag("adaptive", &P::adaptive,
              "curvature-adaptive sizes within [min, max] from approximation_error, graded")
        .number("min_edge_length", &P::min_edge_length, kInputUnits, at_least(0),
                "smallest adaptive edge length; 0 = use min_edge_length_rel")
        .number("min_edge_length_rel", &P::min_edge_length_rel, kDiagonalFraction, above_to(0, 1),
                "smallest adaptive edge length when min_edge_length is 0")
        .number("max_edge_length", &P::max_edge_length, kInputUnits, at_least(0),
                "largest adaptive edge length; 0 = use max_edge_length_rel")
        .number("max_edge_length_rel", &P::max_edge_length_rel, kDiagonalFraction, in(0, 1),
                "largest adaptive edge length when max_edge_length is 0; 0 = the target edge length")
        .number("approximation_error", &P::approximation_error, kInputUnits, at_least(0),
                "chordal deviation bound of the adaptive sizes; 0 = use approximation_error_rel")
        .number("approximation_error_rel", &P::approximation_error_rel, kDiagonalFraction, above_to(0, 1),
                "chordal deviation bound when approximation_error is 0")
        .number("gradation", &P::gradation, "", in(1, 10), "size gradation between neighbours, like MMG's hgrad")
        .flag("feature_sizing", &P::feature_sizing,
              "cap the sizes on a feature line by its length and grade them into the surroundings, so short CAD "
              "lines and small holes are not spanned by slivers")
        .number("feature_gap_ratio", &P::feature_gap_ratio, "sizes", in(0, 0.5),
                "narrow strips between near-parallel feature lines: closer than this × the size, the weaker line is "
                "released and the strip folds onto the other; wider than that but under the size, sizes of 1.5 × "
                "the gap; corners and line ends closer than this × the size are merged; 0 = off")
        .integer("iterations", &P::iterations, in(1, 200), "split / collapse / flip / relax rounds")
        .number("feature_angle_deg", &P::feature_angle_deg, kDegrees, in(0, 180),
                "feature edges by dihedral angle when no features stage ran")
        .number("corner_angle_deg", &P::corner_angle_deg, kDegrees, in(0, 180),
                "corner angle when no features stage ran")
        .flag("recover_features", &P::recover_features,
              "recover chamfered (aliased) sharp edges first: band vertices onto the tangent-plane intersection; for "
              "sampled surfaces (marching cubes or tetrahedra from another tool), off by default because on a CAD "
              "tessellation it also takes designed chamfers and one-segment fillets for aliasing")
        .number("recovery_edge_angle_deg", &P::recovery_edge_angle_deg, kDegrees, {0, 180, true, true},
                "two normal clusters at least this far apart form a chamfered sharp edge")
        .number("recovery_cluster_angle_deg", &P::recovery_cluster_angle_deg, kDegrees, above_to(0, 45),
                "normal spread of one plane of a chamfered edge")
        .number("recovery_max_move", &P::recovery_max_move, "local mean edge lengths", above_to(0, 10),
                "largest recovery move")
        .flag("project", &P::project, "project the vertices back to the reference surface")
        .choice("project_onto", &P::project_onto, {"input", "reference"},
                "the surface projected onto when the mesh carries no target surface from an earlier stage: this "
                "stage's input, or the job's reference")
        .number("relaxation", &P::relaxation, "", above_to(0, 1),
                "tangential relaxation step, 1 = to the area-weighted centroid")
        .number("polish_angle_deg", &P::polish_angle_deg, kDegrees, in(0, 60),
                "after the rounds, flip edges and move smooth vertices of faces under this angle that touch no "
                "corner, when that raises the smallest angle; 0 = off")
        .integer("untangle_rounds", &P::untangle_rounds, in(0, 20),
                 "after the polish, faces of self-intersecting pairs (sheets closer than the chords sag) get half their "
                 "size and the rounds run twice more, while the pairs fall, up to this many times; 0 = no search");
    return p;
  }();
  return t;
}

}  // namespace meshprep
