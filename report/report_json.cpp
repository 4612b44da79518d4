// QualityReport → JSON. Key names follow the report schema; units are in the names.
#include "report/report_json.h"

#include "pipeline/clean.h"
#include "pipeline/decimate.h"
#include "pipeline/features.h"
#include "pipeline/isosurface.h"
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "pipeline/wrap.h"
#include "report/report_schema_data.h"
#include "report/result_json.h"

#include <cmath>
#include <string>

namespace meshprep::report {

using nlohmann::json;

json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

namespace {

json histogram_json(const Histogram& h) {
  json j{{"lo_deg", h.lo_deg}, {"bin_width_deg", h.bin_width_deg}, {"counts", h.counts}};
  if (!h.area_fractions.empty()) {
    json fractions = json::array();
    for (double f : h.area_fractions) fractions.push_back(finite_or_null(f));
    j["area_fractions"] = std::move(fractions);
  }
  return j;
}

json angle_stats_json(const AngleStats& s) {
  return {{"count", s.count},        {"mean_deg", finite_or_null(s.mean_deg)}, {"std_deg", finite_or_null(s.std_deg)},
          {"min_deg", finite_or_null(s.min_deg)}, {"max_deg", finite_or_null(s.max_deg)},
          {"p25_deg", finite_or_null(s.p25_deg)}, {"p50_deg", finite_or_null(s.p50_deg)},
          {"p75_deg", finite_or_null(s.p75_deg)}, {"p95_deg", finite_or_null(s.p95_deg)},
          {"p99_deg", finite_or_null(s.p99_deg)}, {"iqr_deg", finite_or_null(s.iqr_deg)},
          {"histogram", histogram_json(s.histogram)}};
}

json deviation_json(const DeviationStats& s) {
  return {{"samples", s.samples},
          {"area", finite_or_null(s.area)},
          {"mean_deg", finite_or_null(s.mean_deg)},
          {"rms_deg", finite_or_null(s.rms_deg)},
          {"p50_deg", finite_or_null(s.p50_deg)},
          {"p95_deg", finite_or_null(s.p95_deg)},
          {"p99_deg", finite_or_null(s.p99_deg)},
          {"max_deg", finite_or_null(s.max_deg)},
          {"area_fraction_over_1deg", finite_or_null(s.area_fraction_over_1deg)},
          {"area_fraction_over_5deg", finite_or_null(s.area_fraction_over_5deg)},
          {"area_fraction_over_10deg", finite_or_null(s.area_fraction_over_10deg)},
          {"histogram", histogram_json(s.histogram)}};
}

json topology_json(const TopologyReport& t) {
  json examples = json::array();
  for (const auto& [a, b] : t.self_intersection_examples) examples.push_back({a, b});
  return {{"vertices", t.vertices},
          {"edges", t.edges},
          {"faces", t.faces},
          {"components", t.components},
          {"connected_parts", t.connected_parts},
          {"boundary_edges", t.boundary_edges},
          {"boundary_loops", t.boundary_loops},
          {"nonmanifold_edges", t.nonmanifold_edges},
          {"nonmanifold_vertices", t.nonmanifold_vertices},
          {"isolated_vertices", t.isolated_vertices},
          {"orientation_consistent", t.orientation_consistent},
          {"self_intersections_checked", t.self_intersections_checked},
          {"self_intersecting_pairs", t.self_intersections_checked ? json(t.self_intersecting_pairs) : json(nullptr)},
          {"self_intersection_examples", std::move(examples)},
          {"euler_characteristic", t.euler_characteristic},
          {"closed_components", t.closed_components},
          {"genus", t.genus},
          {"closed", t.closed},
          {"manifold", t.manifold},
          {"volume", t.volume ? finite_or_null(*t.volume) : json(nullptr)}};
}

json distance_json(const DistanceReport& d) {
  return {{"hausdorff", finite_or_null(d.hausdorff)},
          {"hausdorff_rel", finite_or_null(d.hausdorff_rel)},
          {"rms", finite_or_null(d.rms)},
          {"rms_rel", finite_or_null(d.rms_rel)},
          {"mean", finite_or_null(d.mean)},
          {"mean_rel", finite_or_null(d.mean_rel)},
          {"forward_max", finite_or_null(d.forward_max)},
          {"backward_max", finite_or_null(d.backward_max)},
          {"forward_rms", finite_or_null(d.forward_rms)},
          {"backward_rms", finite_or_null(d.backward_rms)},
          {"forward_mean", finite_or_null(d.forward_mean)},
          {"backward_mean", finite_or_null(d.backward_mean)},
          {"forward_samples", d.forward_samples},
          {"backward_samples", d.backward_samples},
          {"reference_bbox_diagonal", finite_or_null(d.reference_bbox_diagonal)}};
}

json triangle_json(const TriangleQualityReport& q) {
  return {{"min_angle_deg", finite_or_null(q.min_angle_deg)},
          {"max_angle_deg", finite_or_null(q.max_angle_deg)},
          {"mean_min_angle_deg", finite_or_null(q.mean_min_angle_deg)},
          {"max_aspect_ratio", finite_or_null(q.max_aspect_ratio)},
          {"mean_aspect_ratio", finite_or_null(q.mean_aspect_ratio)},
          {"degenerate_faces", q.degenerate_faces},
          {"count_min_angle_below_1deg", q.count_min_angle_below_1deg},
          {"count_min_angle_below_5deg", q.count_min_angle_below_5deg},
          {"count_min_angle_below_10deg", q.count_min_angle_below_10deg},
          {"count_min_angle_below_20deg", q.count_min_angle_below_20deg},
          {"count_max_angle_above_160deg", q.count_max_angle_above_160deg},
          {"count_max_angle_above_170deg", q.count_max_angle_above_170deg},
          {"count_aspect_above_10", q.count_aspect_above_10},
          {"count_aspect_above_100", q.count_aspect_above_100},
          {"min_quality", finite_or_null(q.min_quality)},
          {"count_quality_below_0_1", q.count_quality_below_0_1},
          {"min_angle_histogram", histogram_json(q.min_angle_histogram)},
          {"max_angle_histogram", histogram_json(q.max_angle_histogram)}};
}

json valence_histogram_json(const std::vector<std::size_t>& h) {
  json j = json::object();
  for (std::size_t v = 0; v < h.size(); ++v)
    if (h[v] > 0) j[std::to_string(v)] = h[v];
  return j;
}

}  // namespace

json quality_to_json(const QualityReport& r) {
  json j;
  j["topology"] = topology_json(r.topology);
  j["normal_jump"] = {{"feature_angle_deg", r.normal_jump.feature_angle_deg},
                      {"features_from_property", r.normal_jump.features_from_property},
                      {"non_feature", angle_stats_json(r.normal_jump.non_feature)},
                      {"feature", angle_stats_json(r.normal_jump.feature)}};
  if (r.normal_deviation) {
    const NormalDeviationReport& d = *r.normal_deviation;
    json nd = deviation_json(d.all);
    nd["flat_angle_deg"] = d.flat_angle_deg;
    nd["orientation_free"] = d.orientation_free;
    nd["reference_orientation"] = d.reference_orientation;
    nd["reference_consistent"] = d.reference_consistent;
    nd["opposed_area_fraction"] = finite_or_null(d.opposed_area_fraction);
    nd["by_class"] = {{"flat", deviation_json(d.flat)}, {"blend", deviation_json(d.blend)}, {"feature", deviation_json(d.feature)}};
    j["normal_deviation"] = std::move(nd);
  } else {
    j["normal_deviation"] = nullptr;
  }
  j["distance"] = r.distance ? distance_json(*r.distance) : json(nullptr);
  j["triangle_quality"] = triangle_json(r.triangle_quality);
  j["valence"] = {{"interior_histogram", valence_histogram_json(r.valence.interior_histogram)},
                  {"boundary_histogram", valence_histogram_json(r.valence.boundary_histogram)},
                  {"interior_vertices", r.valence.interior_vertices},
                  {"boundary_vertices", r.valence.boundary_vertices},
                  {"isolated_vertices", r.valence.isolated_vertices},
                  {"valence6_share", finite_or_null(r.valence.valence6_share)}};
  j["time_s"] = finite_or_null(r.time_s);
  return j;
}

json exact_deviation_to_json(const CsgDeviation& d) {
  return {{"surface", "exact CSG"},
          {"faces", d.faces},
          {"samples", d.samples},
          {"area", d.area},
          {"area_fraction_over_1deg", d.share_over_1deg},
          {"area_fraction_over_5deg", d.share_over_5deg},
          {"area_fraction_over_10deg", d.share_over_10deg},
          {"p50_deg", d.normal_p50_deg},
          {"p95_deg", d.normal_p95_deg},
          {"max_deg", d.normal_max_deg},
          {"max_distance", d.max_distance},
          {"rms_distance", d.rms_distance},
          {"max_distance_rel", d.max_distance_rel},
          {"rms_distance_rel", d.rms_distance_rel},
          {"bbox_diagonal", d.bbox_diagonal},
          {"crease_samples", d.crease_samples},
          {"exact", d.exact}};
}

json stage_details_schemas() {
  return {{"clean", result_schema<CleanResult>("what clean changed")},
          {"features", result_schema<FeaturesResult>("what features found")},
          {"decimate", result_schema<DecimateResult>("what decimate achieved")},
          {"resample_blends", result_schema<ResampleBlendsResult>("what resample_blends found and resampled")},
          {"remesh", result_schema<RemeshResult>("what remesh achieved")},
          {"isosurface", result_schema<IsosurfaceStageResult>("what the extraction built")},
          {"wrap", result_schema<WrapResult>("what the wrap built")}};
}

// The shipped schema with the stage details generated from the Result tables (the shipped file
// is this function's output, so regenerating it is idempotent).
nlohmann::json report_schema() {
  json schema = json::parse(kReportSchemaText);
  const json details = stage_details_schemas();
  schema["$defs"]["stage_details"] = details;
  json cases = json::array();
  for (const auto& [type, _] : details.items())
    cases.push_back({{"if", {{"properties", {{"type", {{"const", type}}}}}}},
                     {"then", {{"properties", {{"details", {{"$ref", "#/$defs/stage_details/" + type}}}}}}}});
  schema["properties"]["stages"]["items"]["allOf"] = cases;
  return schema;
}

}  // namespace meshprep::report
