// Exact tri-dexels of a CSG solid (csg_tree.h) on a grid, the `isosurface` stage's producer for
// CSG inputs (the input of Extended Marching Cubes, Kobbelt et al. 2001 §3); bounds, membership
// and measurement against the exact surface: pipeline/csg.h.
//
// Exactness. Along a line every primitive's inside set is computed in closed form (sphere,
// capsule, capped cylinder: quadratics solved around the point of the line nearest the centre /
// axis; box: slabs; torus: the quartic's real roots bracketed between the roots of its
// derivatives, bisected to the last bit and polished by Newton on the tube's distance function;
// mesh: crossings with the triangles by a watertight 2D edge test, parity), with the exact
// outward normal at every end. Booleans are interval set operations along the line (normals of
// subtracted parts flipped). A transform maps the line into the child's frame (an affine map
// keeps lines straight and the line parameter unchanged); normals map by the inverse transpose.
// Milling: a flat tool swept along a segment is the convex set {q : q - p0 - τv ∈ C, τ ∈ [0,1]}
// for the tool cylinder C; along a line (parameter λ) its inside set is the λ-projection of a
// planar convex region in (λ, τ) bounded by one conic (the tool side) and four lines (tool ends,
// τ = 0, 1), found exactly as the extreme λ over the region's vertices and the conic's
// λ-extreme points. A ball tool (length >= 2·radius) is the capsule swept by its ball (a capsule
// again) united with its shank swept as a flat tool. At crease points (two constraints active)
// the normal is the adjacent face normal facing the line's travel most (entering: most opposed).
// Limits of "exact": a line grazing a surface (within ~1e-15 relative of tangency) has an
// ill-conditioned crossing (error up to ~sqrt(eps)·radius, inherent to the data); a milling
// segment within ~1e-8 rad of a grid axis but not parallel to it is solved as parallel (error
// ~ angle · segment length). Measured: random tool paths vs bisection of point membership agree
// to <= 7e-15 relative elsewhere.
// Lines lying in a face plane of a box follow TriDexel::inside's convention for points on a
// crossing (inside on a leaving face, outside on an entering one), so the three lines through a
// grid vertex on a grid-aligned face agree.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/csg_tree.h"
#include "pipeline/extract/dexel.h"

#include <memory>
#include <utility>

namespace meshprep {

namespace csg_detail {
struct Compiled;
}

// Exact tri-dexels of the solid on `grid`: crossings tagged with the index of the primitive
// (pre-order index of the leaf among the tree's primitives; milling segments count one each,
// a ball-tool segment two). Lines run in parallel; each primitive is tested only on the lines
// crossing its bounding box (a milling path is a balanced box tree over its segments).
// `progress`: as TriDexel::build_axis's.
TriDexel csg_dexels(const CsgTree& tree, const Grid& grid, const TriDexel::Progress& progress = {});

// A CSG tree compiled once (flat primitive array with child-frame maps, boxes, mesh bins) for
// many queries. Thread-safe queries. The tree's mesh soups are copied; the tree may go away.
class CsgSolid {
 public:
  explicit CsgSolid(const CsgTree& tree);
  ~CsgSolid();
  CsgSolid(CsgSolid&&) noexcept;
  CsgSolid& operator=(CsgSolid&&) noexcept;
  std::pair<Vec3, Vec3> bounds() const;
  bool contains(const Vec3& p) const;
  TriDexel dexels(const Grid& grid, const TriDexel::Progress& progress = {}) const;

 private:
  std::unique_ptr<csg_detail::Compiled> c_;
};

}  // namespace meshprep
