// The table of CleanParams (pipeline/core/params.h): the one declaration of each parameter's
// JSON name, unit, range and doc; the stage checks against it, config/ reads JSON and writes
// the schema with it.
#include "pipeline/clean.h"

namespace meshprep {

const ParamTable<CleanParams>& clean_param_table() {
  using P = CleanParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> p;
    p.number("weld_tolerance", &P::weld_tolerance, kInputUnits, at_least(0),
             "weld distance; 0 = use weld_tolerance_rel")
        .number("weld_tolerance_rel", &P::weld_tolerance_rel, kDiagonalFraction, in(0, 0.1),
                "weld distance when weld_tolerance is 0; 0 welds only bit-identical points")
        .flag("remove_duplicate_faces", &P::remove_duplicate_faces,
              "remove faces repeating an earlier face's vertices, in either orientation")
        .flag("remove_degenerate_faces", &P::remove_degenerate_faces,
              "remove needles by collapses and caps by flips (Botsch & Kobbelt 2001b)")
        .number("degenerate_angle_deg", &P::degenerate_angle_deg, kDegrees, in(0, 30),
                "a face whose smallest angle is below this is degenerate")
        .number("degenerate_max_change_rel", &P::degenerate_max_change_rel, kDiagonalFraction, in(0, 1),
                "largest geometric change of one degenerate-face repair")
        .integer("degenerate_max_passes", &P::degenerate_max_passes, in(1, 1000), "passes of the degenerate-face repair")
        .flag("orient", &P::orient, "orient every component consistently, closed ones outward")
        .count("min_component_faces", &P::min_component_faces, at_least(0),
               "drop components with fewer faces; 0 keeps all")
        .number("min_component_area_rel", &P::min_component_area_rel, "fraction of the total area", in(0, 1),
                "drop components with less area")
        .flag("fill_holes", &P::fill_holes, "fill boundary loops of at most max_hole_edges edges")
        .count("max_hole_edges", &P::max_hole_edges, in(3, 10000), "largest boundary loop filled, in edges");
    return p;
  }();
  return t;
}

}  // namespace meshprep
