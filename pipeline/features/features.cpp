// The features stage (Kobbelt & Botsch, Feature Sensitive Mesh Processing §2-§5): dihedral-angle
// band + boundary + region-border edges, vertex classes, feature lines with trimming, optional
// bilateral normal filtering first (Zheng et al. 2011), curvature fit per vertex (curvature.h).
// Order: face geometry → [filter normals] → dihedral pass → classes → chain → trim (un-mark
// short dihedral lines, then classify and chain again once: the survivors only merge into
// longer lines) → properties → curvature.
#include "pipeline/features.h"

#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/timer.h"
#include "pipeline/features/detail.h"
#include "pipeline/features/normal_filter.h"

#include <cmath>
#include <string>

namespace meshprep {

using namespace features_detail;

namespace {

// Un-marks dihedral lines under the thresholds; returns true when any was dropped.
bool trim_lines(const LineSet& lines, double min_length, std::size_t min_edges,
                std::vector<std::uint8_t>& kind, FeaturesResult& r) {
  bool dropped = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t ne = lines.edge_count(i);
    if (!(lines.length[i] < min_length || ne < min_edges)) continue;
    bool protected_line = false;
    for (std::size_t k = lines.edge_offsets[i]; k < lines.edge_offsets[i + 1]; ++k)
      protected_line |= kind[lines.edges[k]] != kDihedral;
    if (protected_line) continue;
    for (std::size_t k = lines.edge_offsets[i]; k < lines.edge_offsets[i + 1]; ++k) kind[lines.edges[k]] = kNone;
    ++r.lines_dropped;
    r.edges_dropped += ne;
    dropped = true;
  }
  return dropped;
}

void store_features(Mesh& mesh, const std::vector<std::uint8_t>& kind, const std::vector<std::uint8_t>& cls,
                    const LineSet& lines) {
  const FeatureHandles h = feature_properties(mesh);
  for (std::size_t i = 0; i < kind.size(); ++i) {
    const EdgeHandle e(static_cast<int>(i));
    mesh.property(h.edge_feature, e) = kind[i] != kNone;
    mesh.property(h.edge_line, e) = lines.edge_line[i];
  }
  auto& vc = mesh.property(h.vertex_class).data_vector();
  std::copy(cls.begin(), cls.end(), vc.begin());
}

void count(const Mesh& mesh, const std::vector<std::uint8_t>& kind, const std::vector<std::uint8_t>& cls,
           const LineSet& lines, FeaturesResult& r) {
  for (std::size_t i = 0; i < kind.size(); ++i) {
    if (kind[i] == kNone) continue;
    ++r.feature_edges;
    r.boundary_edges += kind[i] == kBoundary;
    r.region_border_edges += kind[i] == kRegionBorder;
    r.dihedral_edges += kind[i] == kDihedral;
  }
  for (auto v : mesh.vertices()) {
    const auto c = static_cast<VertexClass>(cls[static_cast<std::size_t>(v.idx())]);
    r.corners += c == VertexClass::Corner;
    r.line_vertices += c == VertexClass::Line;
    r.line_ends += c == VertexClass::LineEnd;
  }
  r.lines = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    r.closed_lines += lines.closed[i];
    r.total_length += lines.length[i];
  }
}

const int* region_array(const Mesh& mesh) {
  OpenMesh::FPropHandleT<int> h;
  if (!mesh.get_property_handle(h, kFaceRegion)) return nullptr;
  return mesh.property(h).data_vector().data();
}

}  // namespace

FeaturesResult detect_features(Mesh& mesh, const FeaturesParams& params, Context& ctx) {
  check_params(features_param_table(), params, "features");
  ctx.check_cancel();
  const Timer timer;
  FeaturesResult r;
  r.edges = mesh.n_edges();
  if (mesh.has_edge_status())
    for (auto e : mesh.all_edges()) r.edges -= mesh.status(e).deleted();
  std::vector<Vec3> normals;
  std::vector<double> areas;
  compute_face_geometry(mesh, normals, areas);
  ctx.check_cancel();
  if (params.robust) {
    const Timer filter_timer;
    const BilateralNormalResult fr = bilateral_filter_normals(
        mesh, areas, normals,
        {params.robust_iterations, params.robust_sigma_normal, params.robust_sigma_spatial_rel}, ctx);
    r.robust = true;
    r.robust_mean_normal_change_deg = fr.mean_change_deg;
    r.filter_time_s = filter_timer.elapsed_s();
  }
  ctx.progress("features", 0.3);
  const Timer dihedral_timer;
  std::vector<std::uint8_t> kind = classify_edges(mesh, normals, region_array(mesh), params.angle_deg, params.max_angle_deg);
  r.dihedral_time_s = dihedral_timer.elapsed_s();

  const Timer lines_timer;
  std::vector<std::uint8_t> cls = classify_vertices(mesh, kind, params.corner_angle_deg);
  LineSet lines = chain_lines(mesh, kind, cls);
  r.min_line_length_used = resolve_length(params.min_line_length, params.min_line_length_rel, bbox_diagonal(mesh));
  if ((r.min_line_length_used > 0 || params.min_line_edges > 0) &&
      trim_lines(lines, r.min_line_length_used, params.min_line_edges, kind, r)) {
    cls = classify_vertices(mesh, kind, params.corner_angle_deg);
    lines = chain_lines(mesh, kind, cls);
  }
  store_features(mesh, kind, cls, lines);
  count(mesh, kind, cls, lines, r);
  r.lines_time_s = lines_timer.elapsed_s();
  ctx.check_cancel();
  ctx.progress("features", 0.6);

  if (params.curvature) {
    const Timer curvature_timer;
    std::vector<std::uint8_t> feature(kind.size());
    for (std::size_t i = 0; i < kind.size(); ++i) feature[i] = kind[i] != kNone;
    const CurvatureField field = compute_curvature(mesh, normals, areas, feature, params.curvature_rings);
    store_curvature(mesh, field);
    r.curvature = curvature_stats(field, params.curvature_histogram_bins);
    r.curvature_computed = true;
    r.curvature_time_s = curvature_timer.elapsed_s();
  }
  ctx.progress("features", 1.0);
  r.time_s = timer.elapsed_s();
  ctx.log().info("features: {} feature edges ({} dihedral, {} boundary, {} region border), {} lines ({} closed), "
                 "{} corners, {} ends, length {:.6g}; dropped {} lines / {} edges{}; {:.3f} s",
                 r.feature_edges, r.dihedral_edges, r.boundary_edges, r.region_border_edges, r.lines,
                 r.closed_lines, r.corners, r.line_ends, r.total_length, r.lines_dropped, r.edges_dropped,
                 r.robust ? "; robust normals" : "", r.time_s);
  return r;
}

std::vector<FeatureLine> feature_lines(const Mesh& mesh) {
  const FeatureHandles h = find_feature_properties(mesh);
  if (!h.edge_feature.is_valid()) return {};
  std::vector<std::uint8_t> kind(mesh.n_edges(), kNone);
  for (auto e : mesh.edges()) kind[static_cast<std::size_t>(e.idx())] = mesh.property(h.edge_feature, e) ? kDihedral : kNone;
  std::vector<std::uint8_t> cls;
  if (h.vertex_class.is_valid()) {
    cls = mesh.property(h.vertex_class).data_vector();
    // A stale class (another stage changed the edges) must not break the walk: recompute then.
    for (auto v : mesh.vertices()) {
      int degree = 0;
      for (auto oh : mesh.voh_range(v)) degree += kind[static_cast<std::size_t>(oh.idx()) >> 1] != kNone;
      const auto c = static_cast<VertexClass>(cls[static_cast<std::size_t>(v.idx())]);
      const bool consistent = degree == 0 ? c == VertexClass::Smooth
                              : degree == 1 ? c == VertexClass::LineEnd
                              : degree == 2 ? (c == VertexClass::Line || c == VertexClass::Corner)
                                            : c == VertexClass::Corner;
      if (!consistent) { cls = classify_vertices(mesh, kind, FeaturesParams{}.corner_angle_deg); break; }
    }
  } else {
    cls = classify_vertices(mesh, kind, FeaturesParams{}.corner_angle_deg);
  }
  const LineSet lines = chain_lines(mesh, kind, cls);
  std::vector<FeatureLine> out(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    out[i].id = static_cast<int>(i);
    out[i].closed = lines.closed[i];
    for (std::size_t k = lines.offsets[i]; k < lines.offsets[i + 1]; ++k)
      out[i].points.push_back(mesh.point(VertexHandle(static_cast<int>(lines.vertices[k]))));
  }
  return out;
}

FeatureHandles find_feature_properties(const Mesh& mesh) {
  FeatureHandles h;
  mesh.get_property_handle(h.edge_feature, kEdgeFeature);
  mesh.get_property_handle(h.edge_line, kEdgeFeatureLine);
  mesh.get_property_handle(h.vertex_class, kVertexClass);
  mesh.get_property_handle(h.kmin, kVertexKmin);
  mesh.get_property_handle(h.kmax, kVertexKmax);
  mesh.get_property_handle(h.dmin, kVertexDmin);
  mesh.get_property_handle(h.dmax, kVertexDmax);
  return h;
}

FeatureHandles feature_properties(Mesh& mesh) {
  FeatureHandles h = find_feature_properties(mesh);
  auto add_edge = [&](auto& handle, const char* name, auto value) {
    if (handle.is_valid()) return;
    mesh.add_property(handle, name);
    for (auto e : mesh.all_edges()) mesh.property(handle, e) = value;
  };
  auto add_vertex = [&](auto& handle, const char* name, auto value) {
    if (handle.is_valid()) return;
    mesh.add_property(handle, name);
    for (auto v : mesh.all_vertices()) mesh.property(handle, v) = value;
  };
  add_edge(h.edge_feature, kEdgeFeature, false);
  add_edge(h.edge_line, kEdgeFeatureLine, -1);
  add_vertex(h.vertex_class, kVertexClass, static_cast<std::uint8_t>(VertexClass::Smooth));
  return h;
}

bool is_feature_edge(const Mesh& mesh, EdgeHandle e) {
  OpenMesh::EPropHandleT<bool> h;
  return mesh.get_property_handle(h, kEdgeFeature) && mesh.property(h, e);
}

VertexClass vertex_class(const Mesh& mesh, VertexHandle v) {
  OpenMesh::VPropHandleT<std::uint8_t> h;
  if (!mesh.get_property_handle(h, kVertexClass)) return VertexClass::Smooth;
  return static_cast<VertexClass>(mesh.property(h, v));
}

}  // namespace meshprep
