// The table of ResampleBlendsParams (pipeline/core/params.h): the one declaration of each
// parameter's JSON name, unit, range and doc.
#include "pipeline/resample_blends.h"

#include <algorithm>
#include <cmath>

namespace meshprep {

const ParamTable<ResampleBlendsParams>& resample_blends_param_table() {
  using P = ResampleBlendsParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> p;
    p.number("max_radius", &P::max_radius, kInputUnits, at_least(0),
             "largest blend radius 1/|kmax|; 0 = use max_radius_rel")
        .number("max_radius_rel", &P::max_radius_rel, kDiagonalFraction, above_to(0, 1),
                "the same bound when max_radius is 0")
        .number("min_radius", &P::min_radius, kInputUnits, at_least(0),
                "blends with a smaller fitted radius are kept as they are (0 = none)")
        .number("anisotropy", &P::anisotropy, "|kmin|/|kmax|", above_to(0, 1),
                "a vertex belongs to a blend when |kmin| <= this x |kmax|")
        .count("min_faces", &P::min_faces, at_least(1), "strips with fewer faces are not blends")
        .number("split_radius_rel", &P::split_radius_rel, "", above_to(0, 1),
                "a strip is split where the radii of neighbouring vertices differ by more than this fraction")
        .number("split_angle_deg", &P::split_angle_deg, kDegrees, above_to(0, 90),
                "... or their kmin directions by more than this angle")
        .number("size", &P::size, kInputUnits, at_least(0),
                "size of the mesh around the blends (the following remesh's edge length); 0 = use size_rel")
        .number("size_rel", &P::size_rel, kDiagonalFraction, above_to(0, 1), "the same when size is 0")
        .number("max_normal_jump_deg", &P::max_normal_jump_deg, kDegrees, in(0.5, 90),
                "largest angle between the normals of neighbouring profile samples (n >= opening angle / this)")
        .number("max_aspect_ratio", &P::max_aspect_ratio, "", in(1, 20),
                "largest ratio of rib spacing to profile step")
        .choice("profile", &P::profile, {"keep", "sharp", "chamfer", "radius"},
                "fillets: keep (resample only), sharp (neighbours extended to their intersection), chamfer, or radius (a fillet of profile_radius)")
        .number("profile_radius", &P::profile_radius, kInputUnits, at_least(0),
                "the new fillet radius of profile radius (at most the fillet's own)")
        .number("replace_min_radius", &P::replace_min_radius, kInputUnits, at_least(0),
                "only blends with a fitted radius at least this get the new profile")
        .number("replace_max_radius", &P::replace_max_radius, kInputUnits, at_least(0),
                "... and at most this (0 = no upper bound)")
        .number("replace_max_turn_deg", &P::replace_max_turn_deg, kDegrees, in(1, 170),
                "sharp and chamfer replace only fillets whose neighbours turn by at most this (a rounded end turns more; its walls extended would make a spike)")
        .flag("check_self_intersections", &P::check_self_intersections,
              "blends whose new faces would cross the mesh where the input did not are kept as they were")
        .rule("profile_radius", "must be > 0 when profile is radius",
              [](const P& q) { return q.profile != "radius" || q.profile_radius > 0; })
        .rule("replace_max_radius", "must be 0 or >= replace_min_radius",
              [](const P& q) { return q.replace_max_radius == 0 || q.replace_max_radius >= q.replace_min_radius; });
    return p;
  }();
  return t;
}

std::pair<std::string, std::string> ManualFishbone::violation() const {
  if (spine.size() < 2) return {"spine", "needs at least 2 points"};
  if (spine.size() > kMaxPoints) return {"spine", "has more than " + std::to_string(kMaxPoints) + " points"};
  for (std::size_t i = 0; i < spine.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(spine[i][k])) return {"spine/" + std::to_string(i), "must be finite"};
    if (i > 0 && spine[i] == spine[i - 1]) return {"spine/" + std::to_string(i), "repeats the point before it"};
  }
  if (!(radius > 0) || !std::isfinite(radius)) return {"radius", "must be > 0"};
  double length = 0;
  for (std::size_t i = 1; i < spine.size(); ++i) length += (spine[i] - spine[i - 1]).norm();
  if (!(length <= kMaxLengthRadii * radius)) return {"radius", "is under a millionth of the spine's length"};
  if (!profile.empty()) {
    const auto* field = resample_blends_param_table().find("profile");
    if (std::find(field->choices.begin(), field->choices.end(), profile) == field->choices.end())
      return {"profile", "must be one of 'keep', 'sharp', 'chamfer', 'radius'"};
  }
  if (!(profile_radius >= 0) || !std::isfinite(profile_radius)) return {"profile_radius", "must be >= 0"};
  return {};
}

}  // namespace meshprep
