// Profile replacement around the fishbones (profile.h gives the new profile of a rib): a
// replaced fillet's end chains carried onto its new profile, its new feature lines marked, and
// the vertex blends enclosed by replaced fillets' ends replaced with them (Sharp: the corner
// where the extended neighbours meet; Chamfer: a plane; Radius: the vertex blend carried onto
// the neighbours rounded by the new radius). Private to the resample_blends stage.
#pragma once

#include "pipeline/features.h"
#include "pipeline/resample_blends/fishbone.h"

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace meshprep::blends {

// Splits edge (u, v) at x (on it), keeping the faces' properties (split_copy) and the feature
// flags: only the two halves of a feature edge stay features. Returns the new vertex.
VertexHandle split_edge_at(Mesh& mesh, VertexHandle u, VertexHandle v, const Vec3& x, const FeatureHandles& fh);

// The outward unit normals of the faces outside blend `id` of `work` along a chain, one per
// edge (k joins chain[k] and chain[k + 1], a closed chain's last back to chain[0]); zero where
// the edge has no such face.
std::vector<Vec3> outside_face_normals(const Mesh& mesh, const std::vector<int>& chain, bool closed,
                                       const OpenMesh::FPropHandleT<int>& work, int id);

// The plane of the faces beyond an end chain (outside blend `id` of `work`) when they are one.
bool end_plane_of(const Mesh& mesh, const std::vector<int>& chain, const OpenMesh::FPropHandleT<int>& work, int id, Plane& out);

// A new radius larger than the fillet's own: the faces of the two neighbouring planes (`mid`:
// the sharp profile of a middle rib) that lie within the new fillet's reach of their corner line
// join blend `id` (work and b.faces), until its rims lie beyond the new tangent lines. Returns
// the faces that joined.
std::size_t grow_to_radius(Mesh& mesh, Blend& b, const NewProfile& mid, double radius, const OpenMesh::FPropHandleT<int>& work, int id,
                           const FeatureHandles& fh);

// One fillet headed for a new profile, as the stage hands it around.
struct ReplacedEnds {
  NewProfile profile[2];                      // at the first and last rib
  std::vector<std::pair<int, Vec3>> moved;    // (vertex, old position): for restore_ends
};

// Sharp: splits each end chain where it crosses the new feature line (frame.end_crease), then
// carries every inner vertex of the end chains onto the new profile by central projection from
// the spine (within the end's own plane when the faces beyond it, outside blend `id` of `work`,
// are one). Writes the mesh's points.
void move_ends(Mesh& mesh, const Spine& spine, BlendFrame& frame, const ProfileTarget& target, ReplacedEnds& ends,
               const FeatureHandles& fh, const OpenMesh::FPropHandleT<int>& work, int id);
// Puts the moved vertices back (the blend was not resampled after all).
void restore_ends(Mesh& mesh, const ReplacedEnds& ends);

// A resampled fillet with a new profile, for marking its feature lines and its vertex blends.
struct ReplacedBlend {
  ProfileTarget target;
  double radius = 0;  // fitted (a Radius vertex blend's old centre)
  std::vector<int> rim[2], end[2];
  int end_crease[2] = {-1, -1};
  const ReplacedEnds* ends = nullptr;
  std::vector<std::array<VertexHandle, 2>> creases;  // Sharp: the new feature line's edges
  int line = -1;                                      // Sharp: its e:feature_line id (mark_new_features)
  int report = -1;                                    // the stage's index of the blend
};

// e:feature, e:feature_line and v:class of the new feature lines: Sharp the crease, Chamfer both
// rims (their end vertices become corners). `next_line` is the next free feature line id.
void mark_new_features(Mesh& mesh, ReplacedBlend& b, const FeatureHandles& fh, int& next_line);

// Replaces every patch of faces outside the fishbones (owner < 0) that only the replaced
// fillets' end chains enclose. Returns the number replaced.
// Vertices of a replaced vertex blend get the first adjacent blend's `report` in `touch`.
std::size_t replace_vertex_blends(Mesh& mesh, const std::vector<ReplacedBlend>& blends, const OpenMesh::FPropHandleT<int>& owner,
                                  const FeatureHandles& fh, int& next_line, const OpenMesh::VPropHandleT<int>& touch);

// The next free feature line id (1 + the largest e:feature_line).
int next_feature_line(const Mesh& mesh, const FeatureHandles& fh);

}  // namespace meshprep::blends
