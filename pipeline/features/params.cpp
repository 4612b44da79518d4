// The table of FeaturesParams (pipeline/core/params.h): the one declaration of each parameter's
// JSON name, unit, range and doc.
#include "pipeline/features.h"

namespace meshprep {

const ParamTable<FeaturesParams>& features_param_table() {
  using P = FeaturesParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> p;
    p.number("angle_deg", &P::angle_deg, kDegrees, in(0, 180),
             "an interior edge is a feature when the angle between its face normals exceeds this (0 = flat; "
             "OpenFOAM's includedAngle is 180 minus this; 180 = boundaries and region borders only)")
        .number("max_angle_deg", &P::max_angle_deg, kDegrees, in(0, 180),
                "... and is at most this: the upper end of the band")
        .rule("max_angle_deg", "must be >= angle_deg", [](const P& q) { return q.max_angle_deg >= q.angle_deg; })
        .number("corner_angle_deg", &P::corner_angle_deg, kDegrees, in(0, 180),
                "a line vertex is a corner when the line turns by more than this")
        .number("min_line_length", &P::min_line_length, kInputUnits, at_least(0),
                "drop dihedral feature lines shorter than this; 0 = use min_line_length_rel")
        .number("min_line_length_rel", &P::min_line_length_rel, kDiagonalFraction, in(0, 1),
                "the same bound when min_line_length is 0")
        .count("min_line_edges", &P::min_line_edges, at_least(0), "drop dihedral feature lines with fewer edges")
        .flag("robust", &P::robust,
              "filter the face normals first (bilateral normal filtering) so scanner noise makes no spurious "
              "features; positions unchanged")
        .integer("robust_iterations", &P::robust_iterations, in(1, 200), "bilateral filter iterations")
        .number("robust_sigma_normal", &P::robust_sigma_normal, "|n_i - n_j|", in(0.01, 2), "range sigma of the filter")
        .number("robust_sigma_spatial_rel", &P::robust_sigma_spatial_rel, "mean centroid spacings", above_to(0, 10),
                "spatial sigma of the filter")
        .flag("curvature", &P::curvature, "compute principal curvatures and directions per vertex")
        .integer("curvature_rings", &P::curvature_rings, in(1, 4),
                 "curvature fit neighbourhood in edge rings, never across features")
        .integer("curvature_histogram_bins", &P::curvature_histogram_bins, in(1, 1000), "bins of the curvature histograms");
    return p;
  }();
  return t;
}

}  // namespace meshprep
