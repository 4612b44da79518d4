// The one mesh type of meshprep: an OpenMesh TriMesh with double-precision points, status
// attributes (for deletion and garbage collection) and a per-face region id. Regions are CFD
// patches (STL solids, OBJ groups, PLY face labels); their names live in a mesh property.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstdint>
#include <string>
#include <vector>

namespace meshprep {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
};

using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using Vec3 = OpenMesh::Vec3d;
using VertexHandle = Mesh::VertexHandle;
using FaceHandle = Mesh::FaceHandle;
using EdgeHandle = Mesh::EdgeHandle;
using HalfedgeHandle = Mesh::HalfedgeHandle;

// Named properties shared between stages (pmp-style names).
inline constexpr const char* kFaceRegion = "f:region";        // int32, index into region names
inline constexpr const char* kRegionNames = "m:region_names";  // std::vector<std::string>
inline constexpr const char* kEdgeFeature = "e:feature";      // bool
inline constexpr const char* kEdgeFeatureLine = "e:feature_line";  // int32, -1 when none
inline constexpr const char* kVertexClass = "v:class";        // VertexClass as uint8
// Resampled blends (written by resample_blends, kept by remesh): per face 0 = none, k = the k-th
// resampled blend; per mesh the profile step of each (degrees, index k - 1).
inline constexpr const char* kFaceBlend = "f:blend";              // int32
inline constexpr const char* kBlendSteps = "m:blend_steps";       // std::vector<double>
// The shape the mesh is meant to have when a stage changed it on purpose (resample_blends'
// profile replacement): later stages project onto it and bound distances to it in place of the
// job's reference (core/reference_surface.h: target_surface). In the mesh's coordinates: code that
// moves the whole mesh (a transform) must move it too or drop it.
inline constexpr const char* kTargetSurface = "m:target_surface";  // std::shared_ptr<const ReferenceSurface>

enum class VertexClass : std::uint8_t { Smooth = 0, Line = 1, Corner = 2, LineEnd = 3 };

// Principal curvatures and directions per vertex (written by the features stage). Signed, in
// 1/length, positive = convex (the surface bends away from its outward normal); kVertexKmax is
// the principal curvature of larger magnitude (|kmax| >= |kmin|), so kmin/kmax is in [-1, 1]:
// 1 umbilic (sphere), 0 cylinder-like (blend), -1 saddle. Directions are unit tangent vectors.
inline constexpr const char* kVertexKmin = "v:kmin";  // double
inline constexpr const char* kVertexKmax = "v:kmax";  // double
inline constexpr const char* kVertexDmin = "v:dmin";  // Vec3
inline constexpr const char* kVertexDmax = "v:dmax";  // Vec3

// Face region access. Every mesh made by meshprep has the region property; these helpers
// create it on first use so code handling foreign meshes stays simple.
OpenMesh::FPropHandleT<int> region_property(Mesh& mesh);
int face_region(const Mesh& mesh, FaceHandle f);          // 0 when the mesh has no regions
void set_face_region(Mesh& mesh, FaceHandle f, int region);
std::vector<std::string>& region_names(Mesh& mesh);       // index = region id
std::vector<std::string> region_names(const Mesh& mesh);
// A name for every region id a face uses or a name is given for (0 .. n-1): its name, or
// "region<id>" when it has none (as the report and the .vtp list them).
std::vector<std::string> region_labels(const Mesh& mesh);

// Diagonal of the axis-aligned bounding box of the non-deleted vertices (0 for an empty mesh).
double bbox_diagonal(const Mesh& mesh);

}  // namespace meshprep
