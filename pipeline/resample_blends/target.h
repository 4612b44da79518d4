// The target surface a profile replacement leaves (core/reference_surface.h: target_surface):
// the stage's output, except that each blend resampled with its own profile has its stitches
// (the triangles a later remesh rebuilds) swapped for the faces it replaced, which lie on the
// input surface. A later remesh then projects the stitches' vertices onto the input where the
// shape was kept and onto the new profiles where it was changed.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstdint>
#include <vector>

namespace meshprep::blends {

class TargetSurfaceBuilder {
 public:
  // on = false: every call below does nothing (no profile replaced).
  TargetSurfaceBuilder(Mesh& mesh, bool on);
  // A kept blend's faces, before they are deleted.
  void replaced_faces(const std::vector<int>& faces);
  // A stitch of a kept blend, just added.
  void stitch(FaceHandle f);
  // The mesh's garbage collection (the recorded handles follow it), then the target surface
  // attached to the mesh (without `on`: only the garbage collection).
  void collect_garbage_and_attach();

 private:
  Mesh& mesh_;
  bool on_;
  OpenMesh::FPropHandleT<std::uint8_t> stitch_;
  std::vector<VertexHandle> corners_;  // 3 per replaced face
};

}  // namespace meshprep::blends
