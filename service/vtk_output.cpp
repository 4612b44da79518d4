// The output mesh as VTK PolyData with its per-face quality (vtk_output.h).
#include "service/vtk_output.h"

#include "pipeline/core/mesh_build.h"

namespace meshprep::service {

io::VtpPolyData mesh_vtp(const Mesh& mesh, const QualityFaceFields& fields) {
  TriangleSoup soup = to_soup(mesh);  // the non-deleted elements in order: the order of `fields`
  io::VtpPolyData d;
  d.points = std::move(soup.positions);
  d.triangles = std::move(soup.triangles);
  std::vector<VertexHandle> vertices;
  vertices.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) vertices.push_back(v);
  std::vector<FaceHandle> faces;
  faces.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) faces.push_back(f);
  const std::size_t nf = faces.size();

  d.cell_data.push_back({"region", 1, std::move(soup.face_region)});
  if (fields.normal_deviation_deg.size() == nf) d.cell_data.push_back({"normal_deviation_deg", 1, fields.normal_deviation_deg});
  if (fields.min_angle_deg.size() == nf) d.cell_data.push_back({"min_angle_deg", 1, fields.min_angle_deg});
  if (fields.triangle_quality.size() == nf) d.cell_data.push_back({"triangle_quality", 1, fields.triangle_quality});
  OpenMesh::EPropHandleT<bool> feature;
  if (mesh.get_property_handle(feature, kEdgeFeature)) {
    std::vector<std::uint8_t> count(nf, 0);
    for (std::size_t i = 0; i < nf; ++i)
      for (auto e : mesh.fe_range(faces[i])) count[i] = static_cast<std::uint8_t>(count[i] + (mesh.property(feature, e) ? 1 : 0));
    d.cell_data.push_back({"feature_edges", 1, std::move(count)});
  }
  if (fields.self_intersecting.size() == nf) d.cell_data.push_back({"self_intersecting", 1, fields.self_intersecting});
  OpenMesh::FPropHandleT<int> blend;
  if (mesh.get_property_handle(blend, kFaceBlend)) {
    std::vector<std::int32_t> id(nf);
    for (std::size_t i = 0; i < nf; ++i) id[i] = mesh.property(blend, faces[i]);
    d.cell_data.push_back({"blend", 1, std::move(id)});
  }

  const auto per_vertex = [&](const char* property, const char* name) {
    OpenMesh::VPropHandleT<double> h;
    if (!mesh.get_property_handle(h, property)) return;
    std::vector<float> out(vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) out[i] = static_cast<float>(mesh.property(h, vertices[i]));
    d.point_data.push_back({name, 1, std::move(out)});
  };
  per_vertex(kVertexKmin, "kmin");
  per_vertex(kVertexKmax, "kmax");
  OpenMesh::VPropHandleT<std::uint8_t> vclass;
  if (mesh.get_property_handle(vclass, kVertexClass)) {
    std::vector<std::uint8_t> out(vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) out[i] = mesh.property(vclass, vertices[i]);
    d.point_data.push_back({"vertex_class", 1, std::move(out)});
  }
  d.field_data.push_back({"region_names", region_labels(mesh)});
  return d;
}

}  // namespace meshprep::service
