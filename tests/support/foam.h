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
  std::string log;
};

FoamVerdict foam_surface_check(const std::filesystem::path& mesh);

}  // namespace meshprep::test
