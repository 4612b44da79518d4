#include "pipeline/core/mesh.h"

#include <algorithm>
#include <limits>

namespace meshprep {

namespace {
OpenMesh::MPropHandleT<std::vector<std::string>> names_property(Mesh& mesh) {
  OpenMesh::MPropHandleT<std::vector<std::string>> h;
  if (!mesh.get_property_handle(h, kRegionNames)) mesh.add_property(h, kRegionNames);
  return h;
}
}  // namespace

OpenMesh::FPropHandleT<int> region_property(Mesh& mesh) {
  OpenMesh::FPropHandleT<int> h;
  if (!mesh.get_property_handle(h, kFaceRegion)) {
    mesh.add_property(h, kFaceRegion);
    for (auto f : mesh.faces()) mesh.property(h, f) = 0;
  }
  return h;
}

int face_region(const Mesh& mesh, FaceHandle f) {
  OpenMesh::FPropHandleT<int> h;
  if (!mesh.get_property_handle(h, kFaceRegion)) return 0;
  return mesh.property(h, f);
}

void set_face_region(Mesh& mesh, FaceHandle f, int region) {
  mesh.property(region_property(mesh), f) = region;
}

std::vector<std::string>& region_names(Mesh& mesh) { return mesh.property(names_property(mesh)); }

std::vector<std::string> region_names(const Mesh& mesh) {
  OpenMesh::MPropHandleT<std::vector<std::string>> h;
  if (!mesh.get_property_handle(h, kRegionNames)) return {};
  return mesh.property(h);
}

std::vector<std::string> region_labels(const Mesh& mesh) {
  std::vector<std::string> labels = region_names(mesh);
  std::size_t n = labels.size();
  for (auto f : mesh.faces()) n = std::max(n, static_cast<std::size_t>(std::max(face_region(mesh, f), -1) + 1));
  labels.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    if (labels[i].empty()) labels[i] = "region" + std::to_string(i);
  return labels;
}

double bbox_diagonal(const Mesh& mesh) {
  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  bool any = false;
  for (auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    lo.minimize(p);
    hi.maximize(p);
    any = true;
  }
  return any ? (hi - lo).norm() : 0.0;
}

}  // namespace meshprep
