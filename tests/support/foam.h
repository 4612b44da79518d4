// OpenFOAM's surfaceCheck, the CFD community's own judge of a surface, run from tests
// (`source /usr/share/openfoam/etc/bashrc` first). It always exits 0; its verdicts are in the text.
#pragma once

#include <filesystem>
#include <string>

namespace meshprep::test {

bool have_surface_check();

struct FoamVerdict {
  bool closed = false;      // "Surface is closed. All edges connected to two faces."
  bool no_illegal = false;  // "Surface has no illegal triangles."
  // Counts from the log (-1 when the line is absent): edges "connected to one face" and
  // "connected to >2 faces" (both 0 when closed), "unconnected parts", "zones (connected area
  // with consistent normal)", and the smallest triangle quality (equilateral 1, collapsed 0).
  long long one_face_edges = -1, multi_face_edges = -1, parts = -1, zones = -1;
  double min_quality = -1;
  std::string log;
};

FoamVerdict foam_surface_check(const std::filesystem::path& mesh);

}  // namespace meshprep::test
