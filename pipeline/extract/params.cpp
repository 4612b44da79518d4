// The tables of the grid-extraction stages' Params (pipeline/core/params.h): the one
// declaration of each parameter's JSON name, unit, range and doc.
#include "pipeline/isosurface.h"
#include "pipeline/wrap.h"

namespace meshprep {

const ParamTable<WrapParams>& wrap_param_table() {
  static const ParamTable<WrapParams> t = [] {
    ParamTable<WrapParams> p;
    extraction_rows(p, in(4, 2048), "more than 2048 is refused");
    p.flag("keep_regions", &WrapParams::keep_regions, "output faces keep the region of the input face they came from");
    return p;
  }();
  return t;
}

const ParamTable<IsosurfaceStageParams>& isosurface_stage_param_table() {
  static const ParamTable<IsosurfaceStageParams> t = [] {
    ParamTable<IsosurfaceStageParams> p;
    extraction_rows(p, zero_or(in(4, 2048)),
                    "0 = 64 for CSG, the volume's own spacing for a volume; more than 2048 is refused");
    return p;
  }();
  return t;
}

}  // namespace meshprep
