// Automatic blend detection for the future resample_blends stage (Botsch & Kobbelt 2001a,
// "Resampling feature and blend regions in polygonal meshes for surface anti-aliasing"; Kobbelt
// & Botsch 2003 §4, where detection was semi-automatic). A blend is a connected strip of faces
// whose vertices are strongly anisotropic (|κmin| ≪ |κmax|) with radius 1/|κmax| under a bound;
// its spine is walked along κmin rib by rib, each rib's profile a circle fitted by fit.h.
// Private to the stage: no JSON, no parameter table yet.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>
#include <functional>
#include <vector>

namespace meshprep::blends {

struct BlendDetectParams {
  // Largest blend radius 1/|κmax| (input units); 0 = max_radius_rel decides.
  double max_radius = 0;
  // Largest blend radius as a fraction of the bbox diagonal, used when max_radius is 0.
  double max_radius_rel = 0.1;
  // A vertex is anisotropic when |κmin| <= anisotropy · |κmax| (0..1). 0.4 keeps a torus with
  // major/minor >= 3.5 whole (its inner equator has |κmin/κmax| = r/(R-r)) and cuts the rounded
  // box's spherical corners (ratio 1) off its fillets.
  double anisotropy = 0.4;
  // Growing a strip crosses an edge only when its two smooth vertices' radii 1/|κmax| differ by
  // at most this fraction of the larger (0..1) ...
  double split_radius_rel = 0.25;
  // ... and their κmin directions by at most this angle (degrees, 0..90; dmin's sign ignored).
  double split_angle_deg = 30;
  // Strips with fewer faces are dropped.
  std::size_t min_faces = 10;
};

// One rib of the spine: the fitted profile circle in the plane normal to the spine.
struct BlendProfile {
  Vec3 centre{0, 0, 0};
  Vec3 tangent{0, 0, 0};       // unit spine direction = the rib plane's normal
  double radius = 0;           // signed: > 0 convex, < 0 concave (fillet in a corner)
  double opening_angle = 0;    // angle between the two rim normals (radians), 2π when closed
  double fit_rms = 0;          // RMS residual of the fit (input units)
  std::size_t points = 0;      // rib points used by the fit
};

// A blend the job lists: the rolling ball's centre line (first == last: closed) and its radius.
struct ManualSpine {
  std::vector<Vec3> points;
  double radius = 0;
};

struct Blend {
  int manual = -1;             // index of the ManualSpine it came from, -1 when detected
  std::vector<int> faces;      // face indices
  std::vector<int> vertices;   // vertex indices (all vertices of the faces)
  // The strip's boundary as closed vertex loops, split into rims (boundary runs along the spine,
  // where the blend meets its neighbours) and ends (runs across it).
  std::vector<std::vector<int>> boundary_loops;
  std::vector<std::vector<int>> rims;
  std::size_t end_edges = 0;
  bool closed_profile = false;  // the cross-section closes (full cylinder, torus)
  bool closed_spine = false;    // the spine is a loop (torus, a fillet around a ring)
  std::vector<BlendProfile> spine;  // ribs in spine order (closed_spine: the last joins the first)
  double radius = 0;            // median |radius| over the ribs
  double radius_min = 0, radius_max = 0;
  double fit_rms_max = 0;
};

// Strips on which no rib fits a circle are not returned. Needs e:feature, v:class and
// v:kmin/kmax/dmin/dmax (detect_features with curvature); throws
// Error(InvalidInput, "resample_blends", ...) naming what is missing. The mesh is not changed.
std::vector<Blend> detect_blends(const Mesh& mesh, const BlendDetectParams& params = {});
// The same with the mesh's angle-weighted vertex normals (fit.h) already computed.
// `manual`: listed blends, appended after the detected ones (which give way where they overlap);
// each is returned, with no faces or no spine when none are found around its line.
std::vector<Blend> detect_blends(const Mesh& mesh, const BlendDetectParams& params, std::vector<Vec3> normals,
                                 const std::vector<ManualSpine>& manual = {});

// The boundary of a face set as closed vertex loops, each in its faces' orientation (edges to a
// face outside `inside` or to no face).
std::vector<std::vector<int>> boundary_loops(const Mesh& mesh, const std::vector<int>& faces,
                                             const std::function<bool(FaceHandle)>& inside);

}  // namespace meshprep::blends
