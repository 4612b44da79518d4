// The table of QualityParams (pipeline/core/params.h): the one declaration of each report
// parameter's JSON name, unit, range and doc.
#include "pipeline/quality.h"

namespace meshprep {

const ParamTable<QualityParams>& quality_param_table() {
  using P = QualityParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> p;
    p.number("feature_angle_deg", &P::feature_angle_deg, kDegrees, in(0, 180),
             "edges whose normal jump exceeds this are feature edges in the report, unless a features stage marked "
             "them; OpenFOAM's includedAngle is 180 minus this")
        .number("flat_angle_deg", &P::flat_angle_deg, kDegrees, in(0, 180),
                "reference faces where the normal turns less than this over 1% of the bbox diagonal count as flat, "
                "else blend")
        .rule("flat_angle_deg", "must be <= feature_angle_deg",
              [](const P& q) { return q.flat_angle_deg <= q.feature_angle_deg; })
        .integer("samples_per_face", &P::samples_per_face, in(1, 64),
                 "sample points per face for normal deviation and distance (above 7: rounded up to a square)")
        .flag("self_intersections", &P::self_intersections, "check face pairs for self-intersections")
        .number("histogram_bin_deg", &P::histogram_bin_deg, kDegrees, in(0.01, 45), "bin width of the angle histograms")
        .count("max_examples", &P::max_examples, in(0, 10000), "self-intersecting face pairs listed as examples");
    return p;
  }();
  return t;
}

}  // namespace meshprep
