// The fishbone of one detected blend (Botsch & Kobbelt 2001a; Kobbelt & Botsch 2003 §4, Fig. 8):
// ribs along the spine, each profile sampled as the same regular n-gon arc between the rims,
// joined into a tensor-product grid of quads with one diagonal direction, and stitch strips to
// the blend's own boundary (the input's rim and end vertices, which stay). Private to the
// resample_blends stage.
#pragma once

#include "pipeline/resample_blends/detect.h"
#include "pipeline/resample_blends/profile.h"
#include "pipeline/resample_blends/spine.h"

#include <array>
#include <cstdint>
#include <cstddef>
#include <string>
#include <vector>

namespace meshprep::blends {

struct FishboneParams {
  double size = 0;          // the surrounding mesh's edge length (input units)
  double max_jump_rad = 0;  // largest angle between neighbouring samples' normals
  double max_aspect = 3;    // largest rib spacing / profile step
  ProfileTarget target;     // Keep: resample the fitted circles; else the new profile (fillets)
};

// The blend's boundary arranged for the grid: rows 0 and n (rims, oriented along the spine) and
// the two ends (from the rim-0 side to the rim-n side), as input vertex indices.
struct BlendFrame {
  enum class Kind { Fillet, ClosedFillet, Cylinder, Torus } kind = Kind::Fillet;
  std::vector<int> rim0, rim1;       // Fillet: open chains; ClosedFillet: loops; else empty
  std::vector<int> end0, end1;       // Fillet: open chains; Cylinder: loops; else empty
  std::string failure;               // why the blend's boundary does not fit a fishbone
  int end_crease[2] = {-1, -1};      // Sharp: the vertex of end0 / end1 on the new feature line
  // Profile replacement: the outward unit normal of the face outside the blend on each rim edge
  // (edge k joins rim[k] and rim[k + 1], the last of a loop back to rim[0]); empty = unknown.
  std::vector<Vec3> rim_normal0, rim_normal1;
  // How far from the spine a rib may meet the rims, in fitted radii (larger once the strip has
  // grown into its neighbours for a larger new radius).
  double rim_reach = 1.5;
};
const char* kind_name(BlendFrame::Kind k);
BlendFrame frame_blend(const Blend& b, const Spine& spine, const std::vector<Vec3>& pos);

// The new patch: `points` are new vertices (their fitted-surface normals in `normals`); a
// triangle's id >= 0 is an input vertex, id < 0 the new vertex -1 - id.
struct BlendPatch {
  std::vector<Vec3> points, normals;
  std::vector<std::array<int, 3>> tris;
  // tris[0, strip_tris): the grid; the rest stitch it to the rims and ends.
  std::size_t strip_tris = 0;
  // Per triangle: kept by a later remesh (the grid but its slivers under 10°, and the rim
  // stitches that are fair: every angle >= 15° and within 15° of the fitted surface's normal);
  // the others are remeshed with the surroundings and the vertex blends.
  std::vector<std::uint8_t> locked;
  std::size_t ribs = 0, segments = 0;
  double spacing = 0;   // rib spacing along the spine
  double step_rad = 0;  // largest angle between neighbouring samples' normals
  std::string failure;  // empty = built
  int bad_end = -1;     // the end whose stitch failed (0, 1), else -1
  ProfileTarget target;   // the profile the grid samples (plan_fishbone's)
  ProfileCounts counts;   // segments per part of a new profile (target != Keep)
  // Sharp: the new feature line's edges (vertex ids as in tris).
  std::vector<std::array<int, 2>> creases;
};

// Rib spacing and profile segments for the blend (before its rims are split to the spacing).
void plan_fishbone(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                   const FishboneParams& params, BlendPatch& out);
// The new profile of the rib at `fraction` (0 = start, 0.5 = the middle, 1 = end) of the blend's
// spine range (false, why set, when it cannot be made).
bool profile_at(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos, const ProfileTarget& target,
                double fraction, NewProfile& out, std::string& why);
// The new profiles (target != Keep) at the first and last rib of `plan`, for the end chains;
// false (why set) when one cannot be made.
bool end_profiles(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                  const BlendPatch& plan, NewProfile out[2], std::string& why);
// Moves the vertices at a fillet rim's ends that climb the profile (where the detected strip's
// end is jagged) from the rim to the end they lead to, so the rim stitch stays on its rim.
// max_angle: the largest angle up the profile a rim vertex may be (radians).
void trim_rim_jogs(const Blend& b, const Spine& spine, BlendFrame& frame, const std::vector<Vec3>& pos, double max_angle);
// The grid and its stitches, with the spacing and segments of `plan`; `normals` are the input's
// vertex normals (for the orientation and the 60° check of stitch triangles).
BlendPatch build_fishbone(const Blend& b, const Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos,
                          const std::vector<Vec3>& normals, const BlendPatch& plan);

}  // namespace meshprep::blends
