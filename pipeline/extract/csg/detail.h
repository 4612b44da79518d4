// Internal to pipeline/extract/csg/: the CSG tree compiled into flat arrays (primitives with their
// accumulated child-frame map and world box, a boolean operation tree over them), and the
// per-primitive exact kernels (line intervals, membership, closest surface point).
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/csg_tree.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace meshprep::csg_detail {

struct Mat3 {
  std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  Vec3 mul(const Vec3& v) const {
    return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
  }
  Vec3 mul_t(const Vec3& v) const {  // transpose times v
    return {m[0] * v[0] + m[3] * v[1] + m[6] * v[2], m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
            m[2] * v[0] + m[5] * v[1] + m[8] * v[2]};
  }
  Mat3 operator*(const Mat3& o) const {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[3 * i + j] = m[3 * i] * o.m[j] + m[3 * i + 1] * o.m[3 + j] + m[3 * i + 2] * o.m[6 + j];
    return r;
  }
};

// x -> M x + t
struct Affine {
  Mat3 M;
  Vec3 t{0, 0, 0};
  Vec3 apply(const Vec3& x) const { return M.mul(x) + t; }
  Affine operator*(const Affine& o) const { return {M * o.M, M.mul(o.t) + t}; }
};

enum class PrimKind : std::uint8_t { Sphere, Box, Cylinder, Capsule, Torus, Sweep, Mesh };

struct Prim {
  PrimKind kind = PrimKind::Sphere;
  // Geometry in the primitive's own frame:
  //   Sphere: p0 centre, r.  Box: p0 min, p1 max.  Cylinder / Capsule: p0 = a, p1 = b, r.
  //   Torus: p0 centre, u, v, w orthonormal (w the axis), r major, r2 minor.
  //   Sweep (flat tool): tip moves p0 -> p1, tool = {|xy| <= r, z in [z0, z1]} above the tip.
  Vec3 p0{0, 0, 0}, p1{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0}, w{0, 0, 1};
  double r = 0, r2 = 0, z0 = 0, z1 = 0;
  int mesh = -1;  // Mesh: index into Compiled::meshes (triangles already in world coordinates)
  // local = to_local(world); world = to_world(local). identity == true: no transform above.
  bool identity = true;
  bool similarity = true;  // to_world is a rotation times a uniform scale plus a translation
  double scale = 1;        // the uniform scale of to_world when similarity
  Affine to_local, to_world;
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};  // world bounding box
};

struct OpNode {
  enum class Type : std::uint8_t { Prim, Union, Intersection, Difference };
  Type type = Type::Prim;
  int prim = -1;
  std::vector<int> kids;
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};  // world bounding box (may be empty: lo > hi)
};

// A closed triangle mesh in world coordinates with 2D bins per axis for line queries.
struct MeshData {
  std::vector<Vec3> tri;  // 3 per triangle
  std::vector<Vec3> normal;  // unit, one per triangle
  struct Bins {
    double lo_b = 0, lo_c = 0, inv_cell = 1;
    int nb = 1, nc = 1;
    std::vector<std::uint32_t> offset, items;
  };
  std::array<Bins, 3> bins;
  std::unique_ptr<ReferenceSurface> surface;  // built only for closest-point queries
};

struct Hit {
  double t = 0;
  Vec3 n{0, 0, 0};
  std::int32_t tag = -1;
};
struct Ival {
  Hit in, out;
};

struct Compiled {
  std::vector<Prim> prims;
  std::vector<OpNode> ops;
  std::vector<MeshData> meshes;
  int root = -1;
  std::size_t depth = 1;  // of the operation tree
  bool similarity_only = true;
};

// Throws Error(InvalidJob) on a structurally invalid tree, Error(InvalidInput) on a mesh
// primitive whose soup is missing or has bad indices. closest_queries: also build the mesh
// primitives' closest-point structures (needed by prim_closest only).
Compiled compile(const CsgTree& tree, bool closest_queries = false);
bool eval_point(const Compiled& c, int node, const Vec3& x);

// The inside intervals of primitive `p` along the world line o + t·d (t increasing), appended to
// `out` sorted and disjoint, each of positive length, world normals, tag = prim index.
// Mesh primitives accept only axis-aligned d.
void prim_line(const Compiled& c, int prim, const Vec3& o, const Vec3& d, std::vector<Ival>& out);

bool prim_contains(const Compiled& c, int prim, const Vec3& x);

// Closest point of a primitive's surface to x (world): the point, its signed distance (< 0 inside)
// and up to 3 candidate unit outward normals (more than one on an edge / corner).
struct SurfacePoint {
  Vec3 p{0, 0, 0};
  double sd = 0;
  std::array<Vec3, 3> n{};
  int normals = 0;
};
// preferred: for a mesh primitive, ties between faces (a point in front of an edge) go to the
// face whose normal is closest to it.
SurfacePoint prim_closest(const Compiled& c, int prim, const Vec3& x, const Vec3* preferred = nullptr);

// Kernels in the primitive's own frame (csg_primitives.cpp, csg_milling.cpp).
void sphere_line(const Vec3& c, double r, const Vec3& o, const Vec3& d, std::vector<Ival>& out);
void box_line(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& d, std::vector<Ival>& out);
void cylinder_line(const Vec3& a, const Vec3& b, double r, const Vec3& o, const Vec3& d, std::vector<Ival>& out);
void capsule_line(const Vec3& a, const Vec3& b, double r, const Vec3& o, const Vec3& d, std::vector<Ival>& out);
void torus_line(const Prim& t, const Vec3& o, const Vec3& d, std::vector<Ival>& out);
void sweep_line(const Prim& s, const Vec3& o, const Vec3& d, std::vector<Ival>& out);
void mesh_line(const MeshData& m, int axis, const Vec3& o, double h, std::vector<Ival>& out, std::vector<Hit>& scratch);

bool mesh_contains(const MeshData& m, const Vec3& x);
double sweep_signed_distance(const Prim& s, const Vec3& x, double* tau);
bool sweep_contains(const Prim& s, const Vec3& x);
SurfacePoint cylinder_closest_point(const Vec3& a, const Vec3& b, double r, const Vec3& x);
// Builds the bins of a mesh primitive (tri and normal filled).
void build_mesh_bins(MeshData& m);
// Makes every triangle normal point out of the (parity) solid; needs the bins.
void orient_mesh_normals(MeshData& m);
SurfacePoint local_closest(const Prim& p, const Vec3& x);  // not for Mesh

// Real roots of sum coef[i] x^i (degree <= 4, coef[deg] != 0) in [lo, hi], ascending; returns count.
int real_roots(const double* coef, int deg, double lo, double hi, double* roots);

}  // namespace meshprep::csg_detail
