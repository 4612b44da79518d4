// Exact tri-dexels of analytic solids for the isosurface / wrap tests: a solid is given by its
// sorted, disjoint inside intervals (with the outward normals at both ends) along any
// axis-parallel line; union and difference of solids are interval operations on each line.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/extract/dexel.h"

#include <functional>
#include <vector>

namespace meshprep::test {

struct Interval {
  double lo = 0, hi = 0;      // world coordinate along the line's axis
  Vec3 n_lo{0, 0, 0}, n_hi{0, 0, 0};  // outward unit normals at lo and hi
};
using Intervals = std::vector<Interval>;
// Inside intervals of a solid along the line parallel to axis a through p (p[a] is ignored).
using Solid = std::function<Intervals(int a, const Vec3& p)>;

Solid solid_box(const Vec3& lo, const Vec3& hi);
Solid solid_sphere(const Vec3& center, double radius);
// Cylinder along z with axis (cx, cy), from z0 to z1.
Solid solid_cylinder_z(double cx, double cy, double radius, double z0, double z1);
Solid solid_union(Solid a, Solid b);
Solid solid_difference(Solid a, Solid b);

Intervals unite(const Intervals& a, const Intervals& b);
Intervals subtract(const Intervals& a, const Intervals& b);

// The tri-dexel of a solid on a grid (inline: the support library links only meshprep_core).
inline TriDexel make_dexels(const Grid& grid, const Solid& solid) {
  TriDexel d(grid);
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    d.build_axis(a, [&](int ib, int ic, std::vector<Crossing>& out) {
      Vec3 p = grid.origin;
      p[b] += ib * grid.h;
      p[c] += ic * grid.h;
      for (const Interval& iv : solid(a, p)) {
        out.push_back({(iv.lo - grid.origin[a]) / grid.h, iv.n_lo, 0});
        out.push_back({(iv.hi - grid.origin[a]) / grid.h, iv.n_hi, 0});
      }
    });
  }
  return d;
}

}  // namespace meshprep::test
