// Filleted shapes with exact blends, for the blend detection and resampling tests and benches:
// rounded boxes (exact quarter-cylinder fillets, sphere-octant corners), a fillet at a
// cylinder's foot (a closed spine), a variable-radius fillet, and rigid motions to sweep poses.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

namespace meshprep::test {

// Rotation by `angle` about unit `axis` (Rodrigues), then a shift.
Vec3 rigid(const Vec3& p, const Vec3& axis, double angle, const Vec3& shift);
void transform(TriangleSoup& s, const Vec3& axis, double angle, const Vec3& shift);

// A box [-a, a]^3 grown by r (Minkowski sum with a ball): exact quarter-cylinder fillets of radius
// r on the 12 edges (2k segments per quarter... see blend_shapes.cpp) and sphere-octant corners;
// `m` segments across the flat part.
TriangleSoup rounded_box(double a, double r, int k, int m);
// A closed tube: ring q of `rings` has np vertices grid[q * np + j], periodic in j; the first and
// last rings are fanned to `start` and `end`. Oriented outward.
TriangleSoup closed_tube(const std::vector<Vec3>& grid, int np, const Vec3& start, const Vec3& end);
// A cylinder of radius R on a plate with an exact concave fillet of radius r at its foot (k
// segments per quarter, n around).
TriangleSoup filleted_foot(double big_r, double r, int n, int k);
// The radius of variable_fillet_bar's fillet at x: r0 up to L/8, linear to r1 at 7L/8, r1 beyond.
double fillet_radius(double x, double len, double r0, double r1);
// A bar [0, L] x [-w, 0] x [-w, 0] whose edge along x at y = z = 0 is rounded with radius
// fillet_radius(x) (an exact quarter circle of k segments per slice), nx slices.
TriangleSoup variable_fillet_bar(double len, double w, double r0, double r1, int nx, int k);

// A convex polygon (counter-clockwise corners in the xy plane) grown by r, extruded over
// z in [0, h]: exact fillets of radius r on its vertical edges (turning by each corner's exterior
// angle, k segments per quarter), sharp edges top and bottom; flat runs of about `seg`, caps of
// concentric rings. Its volume is h (A + P r + pi r^2) for the polygon's area A and perimeter P.
TriangleSoup rounded_prism(const std::vector<std::array<double, 2>>& polygon, double r, int k, double h, double seg);

// An exact surface for deviation measures: its unit normal near a point, and the point's class
// (rounded box: how many coordinates lie outside the inner box, 1 flat, 2 fillet, 3 corner; torus:
// always 2).
struct ExactSurface {
  std::function<Vec3(const Vec3&)> normal;
  std::function<int(const Vec3&)> out;
};
ExactSurface rounded_box_surface(double a);       // rounded_box(a, r, ...) for any r
ExactSurface torus_surface(double major);          // test::torus(major, minor, ...) around z

// Area-weighted p95 and max of the normal deviation (degrees) against `s` over the samples whose
// class is in [min_out, max_out], sampled at each face's centroid and halfway to each corner;
// locked >= 0 keeps only the faces with (f:blend > 0) == (locked > 0).
struct CurvedDeviation {
  double p95 = 0, max = 0;
  std::size_t faces = 0;
};
CurvedDeviation curved_deviation(const Mesh& m, const ExactSurface& s, int min_out = 2, int max_out = 3, int locked = -1);

}  // namespace meshprep::test
