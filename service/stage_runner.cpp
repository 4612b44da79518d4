#include "service/stage_runner.h"

#include "pipeline/clean.h"
#include "pipeline/decimate.h"
#include "pipeline/features.h"
#include "pipeline/isosurface.h"
#include "pipeline/remesh.h"
#include "pipeline/wrap.h"
#include "report/report_json.h"

namespace meshprep::service {

using nlohmann::json;

namespace {

json to_json(const CleanResult& r) {
  return {{"faces_in", r.faces_in},
          {"faces_out", r.faces_out},
          {"vertices_in", r.vertices_in},
          {"vertices_out", r.vertices_out},
          {"vertices_welded", r.vertices_welded},
          {"weld_tolerance_used", r.weld_tolerance_used},
          {"repeated_vertex_faces_removed", r.repeated_vertex_faces_removed},
          {"duplicate_faces_removed", r.duplicate_faces_removed},
          {"opposite_duplicate_faces_removed", r.opposite_duplicate_faces_removed},
          {"degenerate_faces_found", r.degenerate_faces_found},
          {"degenerate_faces_removed", r.degenerate_faces_removed},
          {"needles_collapsed", r.needles_collapsed},
          {"caps_flipped", r.caps_flipped},
          {"degenerate_faces_remaining", r.degenerate_faces_remaining},
          {"nonmanifold_edges_found", r.nonmanifold_edges_found},
          {"nonmanifold_vertices_split", r.nonmanifold_vertices_split},
          {"faces_isolated", r.faces_isolated},
          {"faces_reoriented", r.faces_reoriented},
          {"orientation_conflicts", r.orientation_conflicts},
          {"components", r.components},
          {"components_flipped", r.components_flipped},
          {"components_removed", r.components_removed},
          {"faces_in_removed_components", r.faces_in_removed_components},
          {"holes_filled", r.holes_filled},
          {"hole_faces_added", r.hole_faces_added},
          {"holes_left_open", r.holes_left_open},
          {"boundary_loops", r.boundary_loops},
          {"unreferenced_vertices_removed", r.unreferenced_vertices_removed},
          {"time_s", r.time_s}};
}

json to_json(const ValueHistogram& h) { return {{"lo", h.lo}, {"bin_width", h.bin_width}, {"counts", h.counts}}; }

json to_json(const CurvatureStats& c) {
  return {{"vertices", c.vertices},
          {"undefined_vertices", c.undefined_vertices},
          {"kmax_min", c.kmax_min},
          {"kmax_max", c.kmax_max},
          {"kmin_min", c.kmin_min},
          {"kmin_max", c.kmin_max},
          {"abs_kmax_p50", c.abs_kmax_p50},
          {"abs_kmax_p95", c.abs_kmax_p95},
          {"abs_kmax_p99", c.abs_kmax_p99},
          {"ratio_p50", c.ratio_p50},
          {"kmax_histogram", to_json(c.kmax)},
          {"ratio_histogram", to_json(c.ratio)}};
}

json to_json(const FeaturesResult& r) {
  json j = {{"edges", r.edges},
            {"feature_edges", r.feature_edges},
            {"boundary_edges", r.boundary_edges},
            {"region_border_edges", r.region_border_edges},
            {"dihedral_edges", r.dihedral_edges},
            {"lines", r.lines},
            {"closed_lines", r.closed_lines},
            {"corners", r.corners},
            {"line_vertices", r.line_vertices},
            {"line_ends", r.line_ends},
            {"total_length", r.total_length},
            {"lines_dropped", r.lines_dropped},
            {"edges_dropped", r.edges_dropped},
            {"min_line_length_used", r.min_line_length_used},
            {"robust", r.robust},
            {"robust_mean_normal_change_deg", r.robust_mean_normal_change_deg},
            {"filter_time_s", r.filter_time_s},
            {"dihedral_time_s", r.dihedral_time_s},
            {"lines_time_s", r.lines_time_s},
            {"curvature_time_s", r.curvature_time_s},
            {"time_s", r.time_s}};
  j["curvature"] = r.curvature_computed ? to_json(r.curvature) : json();
  return j;
}

json to_json(const DecimateResult& r) {
  return {{"faces_in", r.faces_in},
          {"faces_out", r.faces_out},
          {"vertices_in", r.vertices_in},
          {"vertices_out", r.vertices_out},
          {"target_faces", r.target_faces},
          {"reached_target", r.reached_target},
          {"collapses", r.collapses},
          {"passes", r.passes},
          {"concurrent_collapses", r.concurrent_collapses},
          {"feature_edges_in", r.feature_edges_in},
          {"feature_edges_out", r.feature_edges_out},
          {"corners", r.corners},
          {"features_from_property", r.features_from_property},
          {"refused_by_flip", r.refused_by_flip},
          {"refused_by_fold", r.refused_by_fold},
          {"refused_by_link", r.refused_by_link},
          {"refused_by_degenerate", r.refused_by_degenerate},
          {"refused_by_normal", r.refused_by_normal},
          {"refused_by_error", r.refused_by_error},
          {"refused_by_quality", r.refused_by_quality},
          {"refused_by_feature", r.refused_by_feature},
          {"refused_by_self_intersection", r.refused_by_self_intersection},
          {"max_quadric_error", r.max_quadric_error},
          {"max_error_bound", r.max_error_bound},
          {"achieved_max_error", r.achieved_max_error < 0 ? json() : json(r.achieved_max_error)},
          {"time_s", r.time_s}};
}

json to_json(const RemeshResult& r) {
  return {{"faces_in", r.faces_in},
          {"faces_out", r.faces_out},
          {"vertices_in", r.vertices_in},
          {"vertices_out", r.vertices_out},
          {"target_edge_length", r.target_edge_length},
          {"min_size", r.min_size},
          {"max_size", r.max_size},
          {"splits", r.splits},
          {"collapses", r.collapses},
          {"flips", r.flips},
          {"relax_reverted", r.relax_reverted},
          {"iterations", r.iterations},
          {"features_from_property", r.features_from_property},
          {"feature_edges_in", r.feature_edges_in},
          {"feature_edges_out", r.feature_edges_out},
          {"corners", r.corners},
          {"recovered_feature_vertices", r.recovered_feature_vertices},
          {"recovered_corners", r.recovered_corners},
          {"recovery_flips", r.recovery_flips},
          {"recovered_feature_edges", r.recovered_feature_edges},
          {"recovery_rejected", r.recovery_rejected},
          {"released_feature_edges", r.released_feature_edges},
          {"strip_sized_vertices", r.strip_sized_vertices},
          {"merged_fixed_vertices", r.merged_fixed_vertices},
          {"polish_operations", r.polish_operations},
          {"min_angle_deg", r.min_angle_deg},
          {"min_angle_non_corner_deg", r.min_angle_non_corner_deg},
          {"valence6_share", r.valence6_share},
          {"max_distance", r.max_distance},
          {"setup_time_s", r.setup_time_s},
          {"recover_time_s", r.recover_time_s},
          {"split_time_s", r.split_time_s},
          {"collapse_time_s", r.collapse_time_s},
          {"flip_time_s", r.flip_time_s},
          {"relax_time_s", r.relax_time_s},
          {"polish_time_s", r.polish_time_s},
          {"time_s", r.time_s}};
}

json to_json(const IsosurfaceResult& s) {
  return {{"band_cells", s.band_cells},
          {"closure_cells", s.closure_cells},
          {"surface_cells", s.surface_cells},
          {"loops", s.loops},
          {"feature_loops", s.feature_loops},
          {"edge_points", s.edge_points},
          {"corner_points", s.corner_points},
          {"center_points", s.center_points},
          {"synthesized_crossings", s.synthesized_crossings},
          {"flips", s.flips},
          {"feature_edges", s.feature_edges},
          {"faces", s.faces},
          {"vertices", s.vertices},
          {"closed", s.closed},
          {"manifold", s.manifold},
          {"memory_peak_bytes", s.memory_peak_bytes},
          {"time_band_s", s.time_band_s},
          {"time_cells_s", s.time_cells_s},
          {"time_flip_s", s.time_flip_s},
          {"time_mesh_s", s.time_mesh_s},
          {"time_s", s.time_s}};
}

json to_json(const Grid& g) {
  return {{"cells", {g.n[0] - 1, g.n[1] - 1, g.n[2] - 1}}, {"cell_size", g.h}, {"origin", {g.origin[0], g.origin[1], g.origin[2]}}};
}

json to_json(const IsosurfaceStageResult& r) {
  return {{"grid", to_json(r.grid)},
          {"crossings", r.crossings},
          {"dexel_bytes", r.dexel_bytes},
          {"dexel_time_s", r.dexel_time_s},
          {"surface", to_json(r.surface)},
          {"time_s", r.time_s}};
}

json to_json(const WrapResult& r) {
  return {{"faces_in", r.faces_in},
          {"faces_out", r.faces_out},
          {"vertices_out", r.vertices_out},
          {"grid_vertices", r.grid_vertices},
          {"voxel_size", r.voxel_size},
          {"dexels", {{"triangles", r.dexels.triangles},
                      {"raw_hits", r.dexels.raw_hits},
                      {"crossings", r.dexels.crossings},
                      {"disagreeing_vertices", r.dexels.disagreeing_vertices},
                      {"lines_rebuilt", r.dexels.lines_rebuilt},
                      {"synthesized", r.dexels.synthesized},
                      {"dropped", r.dexels.dropped},
                      {"memory_peak_bytes", r.dexels.memory_peak_bytes},
                      {"time_s", r.dexels.time_s}}},
          {"surface", to_json(r.surface)},
          {"time_dexels_s", r.time_dexels_s},
          {"time_s", r.time_s}};
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

json run_stage(const config::StageSpec& stage, Mesh& mesh, Context& ctx, const SolidInput* solid) {
  return std::visit(Overloaded{[&](const CleanParams& p) { return to_json(clean(mesh, p, ctx)); },
                               [&](const FeaturesParams& p) { return to_json(detect_features(mesh, p, ctx)); },
                               [&](const DecimateParams& p) { return to_json(decimate(mesh, p, ctx)); },
                               [&](const RemeshParams& p) { return to_json(remesh(mesh, p, ctx)); },
                               [&](const WrapParams& p) { return to_json(wrap(mesh, p, ctx)); },
                               [&](const IsosurfaceStageParams& p) {
                                 if (!solid) throw Error(ExitCode::InvalidJob, stage.pointer, "'isosurface' needs a CSG or volume input");
                                 return to_json(isosurface(mesh, p, *solid, ctx));
                               }},
                    stage.params);
}

}  // namespace meshprep::service
