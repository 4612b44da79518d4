// Entry point of the quality report: validates the parameters, flattens the mesh once into
// compact arrays (every metric then runs over flat data in parallel), and runs the metric
// passes in order, with progress and cancellation between them.
#include "pipeline/quality.h"

#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "pipeline/quality/detail.h"

#include <limits>
#include <cmath>
#include <string>

namespace meshprep {

namespace quality_detail {

FlatMesh flatten(const Mesh& mesh) {
  FlatMesh flat;
  flat.vertex_of_handle.assign(mesh.n_vertices(), ~0u);
  flat.face_of_handle.assign(mesh.n_faces(), ~0u);
  flat.positions.reserve(3 * mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    flat.vertex_of_handle[v.idx()] = static_cast<std::uint32_t>(flat.vertex_count());
    const Vec3& p = mesh.point(v);
    flat.positions.insert(flat.positions.end(), {p[0], p[1], p[2]});
  }
  flat.triangles.reserve(3 * mesh.n_faces());
  for (auto f : mesh.faces()) {
    flat.face_of_handle[f.idx()] = static_cast<std::uint32_t>(flat.face_count());
    for (auto v : f.vertices()) flat.triangles.push_back(flat.vertex_of_handle[v.idx()]);
  }
  flat.normals.resize(flat.face_count());
  flat.areas.resize(flat.face_count());
  parallel_for_each_index(flat.face_count(), [&](std::size_t f) {
    const Vec3 a = flat.corner(f, 0), b = flat.corner(f, 1), c = flat.corner(f, 2);
    flat.normals[f] = geom::triangle_normal(a, b, c);
    flat.areas[f] = geom::triangle_area(a, b, c);
  });
  return flat;
}

}  // namespace quality_detail

QualityReport compute_quality(const Mesh& mesh, const QualityParams& params, const ReferenceSurface* reference,
                              Context& ctx) {
  using namespace quality_detail;
  check_params(quality_param_table(), params, "quality");
  Timer timer;
  constexpr const char* kStage = "quality";
  QualityReport report;
  if (mesh.n_vertices() >= std::numeric_limits<std::uint32_t>::max() || mesh.n_faces() >= std::numeric_limits<std::uint32_t>::max())
    throw Error(ExitCode::ResourceLimit, kStage, "mesh has 2^32 or more vertices or faces");
  timer.lap_s();
  auto pass_done = [&](const char* pass, double fraction) {
    ctx.log().debug("quality: {} in {:.3f} s", pass, timer.lap_s());
    ctx.check_cancel();
    ctx.progress(kStage, fraction);
  };
  const FlatMesh flat = flatten(mesh);
  pass_done("flatten", 0.05);
  report.normal_jump = normal_jump(mesh, flat, params);
  pass_done("normal jump", 0.08);
  report.triangle_quality = triangle_quality(flat);
  pass_done("triangle quality", 0.1);
  report.valence = valence(mesh);
  pass_done("valence", 0.15);
  report.topology = topology(mesh, flat, params, ctx);
  pass_done("topology", 0.35);
  if (reference) {
    ReferenceOrientation orientation;
    const std::vector<RegionClass> classes =
        reference_face_classes(*reference, params.feature_angle_deg, params.flat_angle_deg, &orientation);
    pass_done("reference classes", 0.4);
    const bool orientation_free = !orientation.oriented();
    ForwardSamples forward = sample_forward(flat, *reference, classes, params, orientation_free);
    pass_done("forward sampling", 0.65);
    report.distance = distance(flat, *reference, forward, params);
    pass_done("backward sampling", 0.9);
    report.normal_deviation = normal_deviation(forward, params);
    NormalDeviationReport& nd = *report.normal_deviation;
    nd.orientation_free = orientation_free;
    nd.reference_orientation = orientation.describe();
    nd.reference_consistent = orientation.consistent();
    nd.opposed_area_fraction = forward.weight > 0 ? forward.opposed_weight / forward.weight : 0.0;
    if (orientation_free)
      ctx.log().info("quality: the reference is not closed and outward ({}): normal deviation is orientation-free",
                     nd.reference_orientation);
    if (orientation.consistent() && nd.opposed_area_fraction > 0.5)
      ctx.log().warn("quality: {:.0f}% of the output's area faces against the reference's normals (reference: {})",
                     100 * nd.opposed_area_fraction, nd.reference_orientation);
    pass_done("deviation statistics", 0.95);
  }
  report.time_s = timer.elapsed_s();
  ctx.progress(kStage, 1.0);
  ctx.log().info("quality: {} faces, {} self-intersecting pairs, {:.3f} s", report.topology.faces,
                 report.topology.self_intersecting_pairs, report.time_s);
  return report;
}

}  // namespace meshprep
