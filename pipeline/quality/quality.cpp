// Entry point of the quality report: validates the parameters, flattens the mesh once into
// compact arrays (every metric then runs over flat data in parallel), and runs the metric
// passes in order, with progress and cancellation between them.
#include "pipeline/quality.h"

#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "pipeline/core/triangle_bvh.h"
#include "pipeline/quality/detail.h"

#include <algorithm>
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

namespace {

// Before normal_deviation(forward) reorders the samples: they are face by face.
std::vector<float> largest_per_face(const ForwardSamples& forward, std::size_t faces) {
  std::vector<float> out(faces, 0.f);
  if (faces == 0) return out;
  const std::size_t ns = forward.deviation.size() / faces;
  parallel_for_each_index(faces, [&](std::size_t f) {
    float m = 0.f;
    for (std::size_t s = 0; s < ns; ++s) m = std::max(m, forward.deviation[f * ns + s].angle_deg);
    out[f] = m;
  });
  return out;
}

// Smallest angle per face (the regions' figure, and a field), and OpenFOAM's quality when asked.
std::vector<double> min_angle_per_face(const FlatMesh& flat, std::vector<float>* quality) {
  std::vector<double> angle(flat.face_count());
  if (quality) quality->resize(flat.face_count());
  parallel_for_each_index(flat.face_count(), [&](std::size_t f) {
    const Vec3 a = flat.corner(f, 0), b = flat.corner(f, 1), c = flat.corner(f, 2);
    angle[f] = geom::rad_to_deg(geom::triangle_angles(a, b, c).min());
    if (quality) (*quality)[f] = static_cast<float>(geom::openfoam_quality(a, b, c));
  });
  return angle;
}

// Faces and smallest angle per region; `forward` (with a reference): the deviation samples of
// each region's faces, weighted as the whole report's (before normal_deviation reorders them).
std::vector<RegionQuality> region_quality(const Mesh& mesh, const FlatMesh& flat, const std::vector<double>& min_angle,
                                          const ForwardSamples* forward) {
  std::vector<int> region;
  region.reserve(flat.face_count());
  int top = -1;
  for (auto f : mesh.faces()) top = std::max(top, region.emplace_back(std::max(face_region(mesh, f), 0)));
  std::vector<RegionQuality> out(static_cast<std::size_t>(top + 1));
  for (std::size_t r = 0; r < out.size(); ++r) out[r].id = static_cast<int>(r), out[r].min_angle_deg = 180;
  for (std::size_t f = 0; f < flat.face_count(); ++f) {
    RegionQuality& q = out[static_cast<std::size_t>(region[f])];
    ++q.faces;
    q.min_angle_deg = std::min(q.min_angle_deg, min_angle[f]);
  }
  for (RegionQuality& q : out)
    if (q.faces == 0) q.min_angle_deg = 0;
  if (!forward || flat.face_count() == 0) return out;
  const std::size_t ns = forward->deviation.size() / flat.face_count();
  std::vector<std::vector<WeightedAngle>> samples(out.size());
  for (std::size_t f = 0; f < flat.face_count(); ++f) {
    auto& v = samples[static_cast<std::size_t>(region[f])];
    v.insert(v.end(), forward->deviation.begin() + static_cast<std::ptrdiff_t>(f * ns),
             forward->deviation.begin() + static_cast<std::ptrdiff_t>((f + 1) * ns));
  }
  for (std::size_t r = 0; r < out.size(); ++r) {
    auto& v = samples[r];
    if (v.empty()) continue;
    double total = 0, over5 = 0, mx = 0;
    for (const WeightedAngle& w : v) {
      total += w.weight;
      over5 += w.angle_deg > 5 ? w.weight : 0;
      mx = std::max(mx, static_cast<double>(w.angle_deg));
    }
    out[r].normal_deviation_max_deg = mx;
    out[r].area_fraction_over_5deg = total > 0 ? over5 / total : 0;
    out[r].normal_deviation_p95_deg = weighted_percentile(v, 0.95);
  }
  return out;
}

// The report lists a few pairs; the flags need them all (up to the cap), so a mesh that crosses
// is searched once more with room for them.
void flag_self_intersecting_faces(const FlatMesh& flat, const TopologyReport& topology, Context& ctx, QualityFaceFields& fields) {
  if (!topology.self_intersections_checked) return;
  fields.self_intersecting.assign(flat.face_count(), 0);
  if (topology.self_intersecting_pairs == 0) return;
  const SelfIntersections all =
      find_self_intersections(flat.positions, flat.triangles, QualityFaceFields::kMaxFlaggedPairs, nullptr, ctx.cancel_flag());
  ctx.check_cancel();
  for (const auto& [a, b] : all.examples) fields.self_intersecting[a] = fields.self_intersecting[b] = 1;
  fields.self_intersections_complete = all.examples.size() == all.pairs;
}

}  // namespace

}  // namespace quality_detail

QualityReport compute_quality(const Mesh& mesh, const QualityParams& params, const ReferenceSurface* reference,
                              Context& ctx, QualityFaceFields* fields) {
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
  const std::vector<double> min_angle = min_angle_per_face(flat, fields ? &fields->triangle_quality : nullptr);
  pass_done("triangle quality", 0.1);
  report.valence = valence(mesh);
  pass_done("valence", 0.15);
  report.topology = topology(mesh, flat, params, ctx);
  if (fields) flag_self_intersecting_faces(flat, report.topology, ctx, *fields);
  pass_done("topology", 0.35);
  if (reference) {
    ReferenceOrientation orientation;
    const std::vector<RegionClass> classes =
        reference_face_classes(*reference, params.feature_angle_deg, params.flat_angle_deg, &orientation);
    pass_done("reference classes", 0.4);
    const bool orientation_free = !orientation.oriented();
    ForwardSamples forward = sample_forward(flat, *reference, classes, params, orientation_free);
    if (fields) fields->normal_deviation_deg = largest_per_face(forward, flat.face_count());
    report.regions = region_quality(mesh, flat, min_angle, &forward);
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
  if (!reference) report.regions = region_quality(mesh, flat, min_angle, nullptr);
  if (fields) fields->min_angle_deg.assign(min_angle.begin(), min_angle.end());
  report.time_s = timer.elapsed_s();
  ctx.progress(kStage, 1.0);
  ctx.log().info("quality: {} faces, {} self-intersecting pairs, {:.3f} s", report.topology.faces,
                 report.topology.self_intersecting_pairs, report.time_s);
  return report;
}

}  // namespace meshprep
