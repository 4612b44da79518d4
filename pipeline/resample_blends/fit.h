// The profile fit of a blend's rib (Botsch & Kobbelt 2001a, "Resampling feature and blend
// regions in polygonal meshes for surface anti-aliasing"; Kobbelt & Botsch 2003 §4): a circle
// in the plane normal to the spine with centre c and signed radius r such that c = p_i - r n_i
// for every rib point p_i with unit normal n_i. The condition is linear in (c, r), so the fit is
// one 3x3 least-squares solve in the rib plane, exact for exact points and normals on a circle,
// cylinder, sphere or torus. Private to the future resample_blends stage.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>
#include <vector>

namespace meshprep::blends {

struct CircleFit {
  Vec3 centre{0, 0, 0};  // in the rib plane through `origin`
  double radius = 0;     // signed: > 0 convex (centre behind the outward normals), < 0 concave
  double rms = 0;        // RMS in-plane residual |P (c + r n_i - p_i)| (input units)
  bool ok = false;       // false when fewer than 3 points or all normals parallel (a flat rib)
};

// Fit over points[idx[k]], normals[idx[k]] (k < count), both projected into the plane through
// `origin` with unit normal `tangent` (the spine direction); the centre is sought in that plane.
CircleFit fit_rib_circle(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const int* idx,
                         std::size_t count, const Vec3& origin, const Vec3& tangent);

// Angle-weighted vertex normals (Thürmer & Wüthrich 1998) by vertex index: by symmetry they are
// exactly radial on regular-polygon extrusions (OpenSCAD cylinders, fillets), where area
// weighting is biased by the quads' diagonals.
std::vector<Vec3> angle_weighted_normals(const Mesh& mesh);

// A unit vector orthogonal to unit t, and the third axis t x u.
void plane_basis(const Vec3& t, Vec3& u, Vec3& v);

}  // namespace meshprep::blends
