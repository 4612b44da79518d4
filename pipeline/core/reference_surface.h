// The reference surface: an immutable copy of a triangle mesh held in an Embree BVH (built on the first query that needs it), answering
// closest-point queries (rtcPointQuery) and rays. A job builds one from its input as read (or
// its `reference` file) and shares it read-only with every stage and metric; all
// query methods are thread-safe.
#pragma once

#include "pipeline/core/mesh.h"

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

struct RTCSceneTy;  // Embree's opaque scene (RTCScene is RTCSceneTy*)

namespace meshprep {

class Context;

struct ClosestPoint {
  Vec3 point{0, 0, 0};
  Vec3 normal{0, 0, 0};     // unit normal of the reference face that holds `point`
  double distance = 0;      // Euclidean distance from the query point
  std::uint32_t face = ~0u; // index of that face in the reference (0-based, compact)
  bool found = false;
};

struct RayHit {
  double t = 0;
  std::uint32_t face = ~0u;
  Vec3 normal{0, 0, 0};
  bool hit = false;
};

class ReferenceSurface {
 public:
  explicit ReferenceSurface(const Mesh& mesh);
  ReferenceSurface(std::vector<double> positions, std::vector<std::uint32_t> triangles);
  ~ReferenceSurface();
  ReferenceSurface(const ReferenceSurface&) = delete;
  ReferenceSurface& operator=(const ReferenceSurface&) = delete;

  // Closest point on the surface within max_distance (infinite by default).
  ClosestPoint closest_point(const Vec3& p, double max_distance = -1) const;

  // Options for the closest-point query. `hint_face` (a face believed near p, e.g. the answer
  // for a neighbouring sample) seeds the search radius with its exact distance, which makes
  // runs of nearby queries much cheaper; the answer is the same. `preferred_normal` breaks ties
  // between faces at (nearly, within tie_tolerance) equal distance — a point in front of a sharp
  // edge is equally close to both sides — in favour of the face whose normal is closest to it.
  struct QueryOptions {
    double max_distance = -1;               // search radius; < 0 = unbounded
    std::uint32_t hint_face = ~0u;          // ~0u = no hint
    const Vec3* preferred_normal = nullptr; // null = plain nearest
    // With preferred_normal: faces whose unit normal has a dot product with it below this are
    // skipped (the nearest point on a sheet facing the same way; the other wall of a thin plate
    // or a crack is not a projection target). Below -1 = no filter.
    double min_normal_dot = -2;
  };
  ClosestPoint closest_point(const Vec3& p, const QueryOptions& options) const;
  // Distance window inside which two candidate faces count as equally close (1e-9 · bbox diagonal).
  double tie_tolerance() const { return tie_tolerance_; }
  // First hit along origin + t*dir, t in [t_min, t_max].
  RayHit intersect(const Vec3& origin, const Vec3& dir, double t_min = 0, double t_max = -1) const;

  std::size_t face_count() const { return triangles_.size() / 3; }
  std::size_t vertex_count() const { return positions_.size() / 3; }
  Vec3 vertex(std::uint32_t v) const { return {positions_[3 * v], positions_[3 * v + 1], positions_[3 * v + 2]}; }
  Vec3 face_normal(std::uint32_t f) const { return face_normals_[f]; }
  double bbox_diagonal() const { return bbox_diagonal_; }
  const std::vector<double>& positions() const { return positions_; }
  const std::vector<std::uint32_t>& triangles() const { return triangles_; }

 private:
  void build();
  std::vector<double> positions_;
  std::vector<std::uint32_t> triangles_;
  std::vector<Vec3> face_normals_;
  double bbox_diagonal_ = 0;
  double tie_tolerance_ = 0;
  double float_margin_ = 0;  // bound on the float BVH's rounding, added to search radii
  struct Embree;
  // Built on first use (scene()): mutable under the once flag, read-only afterwards.
  void build_bvh() const;
  RTCSceneTy* scene() const;
  mutable std::once_flag embree_once_;
  mutable std::unique_ptr<Embree> embree_;
};

// The mesh's target surface (kTargetSurface): the shape a stage made on purpose, which stages
// that project or bound distances (remesh, decimate) follow instead of the job's reference; the
// quality report still measures against the job's. Null when the mesh carries none.
std::shared_ptr<const ReferenceSurface> target_surface(const Mesh& mesh);
void set_target_surface(Mesh& mesh, std::shared_ptr<const ReferenceSurface> surface);
// What a stage that projects or bounds distances follows: the mesh's target surface, else (with
// job_reference, the stage's project_onto "reference") the job's reference (ctx); null when there
// is neither (the stage then uses its own input).
std::shared_ptr<const ReferenceSurface> surface_to_follow(const Mesh& mesh, const Context& ctx, bool job_reference);

}  // namespace meshprep
