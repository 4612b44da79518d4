#include "service/stage_runner.h"

#include "pipeline/clean.h"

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

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

json run_stage(const config::StageSpec& stage, Mesh& mesh, Context& ctx) {
  return std::visit(Overloaded{[&](const CleanParams& p) { return to_json(clean(mesh, p, ctx)); }}, stage.params);
}

}  // namespace meshprep::service
