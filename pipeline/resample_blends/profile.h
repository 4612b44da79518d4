// Profile replacement (Kobbelt & Botsch 2003 §4, Fig. 8; the CFD defeaturing of small fillets):
// a fillet's rib profile between its two rims replaced by the same two neighbouring surfaces
// (their tangent planes at the rims, extended) joined sharply, by a chamfer between the rims, or
// by a fillet of another radius; and the central projection that carries a blend's end chains
// and its vertex blends onto the new shape. Private to the resample_blends stage.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>
#include <string>
#include <vector>

namespace meshprep::blends {

enum class ProfileMode { Keep, Sharp, Chamfer, Radius };
ProfileMode profile_mode(const std::string& name);  // "keep", "sharp", "chamfer", "radius"

struct ProfileTarget {
  ProfileMode mode = ProfileMode::Keep;
  double radius = 0;  // ProfileMode::Radius
};

// A plane n·x = d with n the outward unit normal (the material is on n·x <= d).
struct Plane {
  Vec3 n{0, 0, 0};
  double d = 0;
};

// One rib of a fillet: the fitted circle's centre, the spine tangent (the rib plane's normal),
// the unit directions from the centre to the two rim crossings, their distances, the signed
// turning angle about the tangent from e0 to e1 and the sign of the radius (+1 convex).
// n0, n1: the outward unit normals of the neighbours' faces at the rim crossings (zero when
// unknown: the circle's own tangents at the rims are taken).
struct RibGeometry {
  Vec3 centre, tangent, e0, e1;
  double r0 = 0, r1 = 0, angle = 0, sign = 1;
  Vec3 n0{0, 0, 0}, n1{0, 0, 0};
};

// The new profile of one rib, in three parts: 0 a straight run from the rim-0 crossing along
// plane 0, 1 an arc (Radius only), 2 a straight run along plane 1 to the rim-1 crossing. Sharp:
// parts 0 and 2 meet at the corner; Chamfer: part 0 runs straight from rim to rim.
class NewProfile {
 public:
  // False (why set) when the rims' tangent lines do not meet ahead of both rims (an opening
  // angle near 0 or 180°) or the new fillet does not fit between the rims.
  bool set(const RibGeometry& g, const ProfileTarget& target, std::string& why);

  double length(int part) const { return len_[part]; }
  // The angle between the neighbours' normals (radians): the crease's (Sharp), the arc's (Radius).
  double turn() const { return turn_; }
  // Radius: the new arc's centre (at distance radius from both planes, in the rib plane).
  const Vec3& arc_centre() const { return arc_centre_; }
  // Part 1's turning angle (radians, unsigned; 0 unless Radius).
  double arc_angle() const { return mode_ == ProfileMode::Radius ? turn_ : 0; }
  // The point of `part` at fraction w in [0, 1], with its outward unit normal.
  Vec3 point(int part, double w, Vec3& normal) const;

  // The tangent planes at the rims (the extended neighbours) and the chamfer's plane, each with
  // the fitted circle's centre on its n·x <= d side (the surface normal is sign · n: outward
  // for a convex fillet, inward for a concave one).
  Plane plane0, plane1, chamfer;
  Vec3 corner{0, 0, 0};       // where the tangent lines meet (Sharp: the new feature line)

 private:
  RibGeometry g_;
  ProfileMode mode_ = ProfileMode::Keep;
  double radius_ = 0;
  Vec3 p0_, p1_, d0_, d1_, q0_, q1_, arc_centre_, u0_;  // u0_: the arc's start direction
  double turn_ = 0, signed_turn_ = 0;
  double len_[3] = {0, 0, 0};
};

// Segments per part, the same on every rib (the grid is a tensor product).
struct ProfileCounts {
  std::size_t part[3] = {0, 0, 0};
  std::size_t total() const { return part[0] + part[1] + part[2]; }
};
// Sample i in [0, total] of the profile with `counts` (0 = rim 0, total = rim 1).
Vec3 profile_sample(const NewProfile& p, const ProfileCounts& counts, std::size_t i, Vec3& normal);

// The point where the ray from `from` through x meets the boundary of the shape bounded by the
// planes and rounded by `radius` (the points at distance `radius` from the planes' intersection
// eroded by `radius`); x itself when the ray does not leave the shape. `from` must lie in the
// eroded intersection.
Vec3 central_projection(const Vec3& from, const Vec3& x, const std::vector<Plane>& planes, double radius);

// The least-squares point on the planes offset inwards by `offset` (rank 3 needed: false when
// the planes do not pin a point, as two planes or nearly parallel ones).
bool planes_point(const std::vector<Plane>& planes, double offset, Vec3& out);

// `planes` with near-duplicates (normals within 1°, offsets within tol) merged.
std::vector<Plane> distinct_planes(const std::vector<Plane>& planes, double tol);

}  // namespace meshprep::blends
