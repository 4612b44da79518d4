// The target surface after a profile replacement (see target.h).
#include "pipeline/resample_blends/target.h"

#include "pipeline/core/reference_surface.h"

#include <memory>
#include <unordered_map>

namespace meshprep::blends {

TargetSurfaceBuilder::TargetSurfaceBuilder(Mesh& mesh, bool on) : mesh_(mesh), on_(on) {
  if (!on_) return;
  mesh_.add_property(stitch_);
  for (auto f : mesh_.faces()) mesh_.property(stitch_, f) = 0;
}

void TargetSurfaceBuilder::replaced_faces(const std::vector<int>& faces) {
  if (!on_) return;
  for (int f : faces)
    for (auto v : mesh_.fv_range(FaceHandle(f))) corners_.push_back(v);
}

void TargetSurfaceBuilder::stitch(FaceHandle f) {
  if (on_) mesh_.property(stitch_, f) = 1;
}

void TargetSurfaceBuilder::collect_garbage_and_attach() {
  if (!on_) {
    mesh_.garbage_collection();
    return;
  }
  // Corners on deleted vertices (a blend's interior) become points of their own, one per vertex;
  // the others follow the garbage collection.
  std::vector<Vec3> extra;
  std::vector<std::int64_t> extra_index(corners_.size(), -1);
  std::unordered_map<int, std::size_t> extra_of;
  std::vector<VertexHandle*> live;
  for (std::size_t i = 0; i < corners_.size(); ++i) {
    const VertexHandle v = corners_[i];
    if (!mesh_.status(v).deleted()) {
      live.push_back(&corners_[i]);
      continue;
    }
    const auto [it, fresh] = extra_of.try_emplace(v.idx(), extra.size());
    if (fresh) extra.push_back(mesh_.point(v));
    extra_index[i] = static_cast<std::int64_t>(it->second);
  }
  std::vector<HalfedgeHandle*> no_halfedges;
  std::vector<FaceHandle*> no_faces;
  mesh_.garbage_collection(live, no_halfedges, no_faces);

  const std::size_t nv = mesh_.n_vertices();
  std::vector<double> positions;
  positions.reserve(3 * (nv + extra.size()));
  for (auto v : mesh_.vertices()) {
    const Vec3& p = mesh_.point(v);
    positions.insert(positions.end(), {p[0], p[1], p[2]});
  }
  for (const Vec3& p : extra) positions.insert(positions.end(), {p[0], p[1], p[2]});
  std::vector<std::uint32_t> triangles;
  triangles.reserve(3 * mesh_.n_faces() + corners_.size());
  for (auto f : mesh_.faces()) {
    if (mesh_.property(stitch_, f)) continue;
    for (auto v : mesh_.fv_range(f)) triangles.push_back(static_cast<std::uint32_t>(v.idx()));
  }
  for (std::size_t i = 0; i < corners_.size(); ++i)
    triangles.push_back(extra_index[i] >= 0 ? static_cast<std::uint32_t>(nv + static_cast<std::size_t>(extra_index[i]))
                                            : static_cast<std::uint32_t>(corners_[i].idx()));
  mesh_.remove_property(stitch_);
  set_target_surface(mesh_, std::make_shared<const ReferenceSurface>(std::move(positions), std::move(triangles)));
}

}  // namespace meshprep::blends
