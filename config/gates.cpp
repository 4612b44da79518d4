// The quality gates a job may set: each names a value of the report (JSON Pointer) and how it
// is compared. CI fails a build on these (exit code 1, outputs still written).
#include "config/job_spec.h"

namespace meshprep::config {

const std::vector<Gate>& gate_catalogue() {
  using K = Gate::Kind;
  static const std::vector<Gate> gates = {
      {"max_normal_deviation_p95_deg", "/normal_deviation/p95_deg", K::Max, 0, true},
      {"max_normal_deviation_p99_deg", "/normal_deviation/p99_deg", K::Max, 0, true},
      {"max_normal_deviation_deg", "/normal_deviation/max_deg", K::Max, 0, true},
      {"max_normal_deviation_mean_deg", "/normal_deviation/mean_deg", K::Max, 0, true},
      {"max_area_fraction_over_5deg", "/normal_deviation/area_fraction_over_5deg", K::Max, 0, true},
      {"max_area_fraction_over_10deg", "/normal_deviation/area_fraction_over_10deg", K::Max, 0, true},
      {"max_opposed_area_fraction", "/normal_deviation/opposed_area_fraction", K::Max, 0, true},
      {"max_hausdorff", "/distance/hausdorff", K::Max, 0, true},
      {"max_hausdorff_rel", "/distance/hausdorff_rel", K::Max, 0, true},
      {"max_rms_distance_rel", "/distance/rms_rel", K::Max, 0, true},
      // Against the exact analytic surface (CSG inputs only; absent otherwise, so the gate fails).
      {"max_exact_area_fraction_over_5deg", "/exact_deviation/area_fraction_over_5deg", K::Max, 0, true},
      {"max_exact_normal_deviation_p95_deg", "/exact_deviation/p95_deg", K::Max, 0, true},
      {"max_exact_distance_rel", "/exact_deviation/max_distance_rel", K::Max, 0, true},
      {"min_angle_deg", "/triangle_quality/min_angle_deg", K::Min, 0, true},
      {"max_angle_deg", "/triangle_quality/max_angle_deg", K::Max, 0, true},
      {"max_aspect_ratio", "/triangle_quality/max_aspect_ratio", K::Max, 0, true},
      {"min_triangle_quality", "/triangle_quality/min_quality", K::Min, 0, true},
      {"max_degenerate_faces", "/triangle_quality/degenerate_faces", K::Max, 0, true},
      {"min_valence6_share", "/valence/valence6_share", K::Min, 0, true},
      {"max_self_intersections", "/topology/self_intersecting_pairs", K::Max, 0, true},
      {"max_boundary_edges", "/topology/boundary_edges", K::Max, 0, true},
      {"max_nonmanifold_edges", "/topology/nonmanifold_edges", K::Max, 0, true},
      {"max_components", "/topology/components", K::Max, 0, true},
      {"min_faces", "/topology/faces", K::Min, 0, true},
      {"max_faces", "/topology/faces", K::Max, 0, true},
      {"closed", "/topology/closed", K::True, 0, true},
      {"manifold", "/topology/manifold", K::True, 0, true},
  };
  return gates;
}

const char* gate_comparison(Gate::Kind kind) {
  switch (kind) {
    case Gate::Kind::Max: return "<=";
    case Gate::Kind::Min: return ">=";
    case Gate::Kind::True: return "== true";
  }
  return "";
}

nlohmann::json gate_limit(const Gate& gate) { return gate.kind == Gate::Kind::True ? nlohmann::json(true) : nlohmann::json(gate.limit); }

}  // namespace meshprep::config
