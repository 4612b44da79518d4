#include "tests/support/foam.h"

#include "tests/support/process.h"

namespace meshprep::test {

namespace {
const char* kFoamRc = "/usr/share/openfoam/etc/bashrc";
}

bool have_surface_check() {
  return std::filesystem::exists(kFoamRc) && std::filesystem::exists("/usr/bin/surfaceCheck");
}

FoamVerdict foam_surface_check(const std::filesystem::path& mesh) {
  TempDir dir("surfacecheck");
  const auto r = run_command("bash -c 'source " + std::string(kFoamRc) + " >/dev/null 2>&1; cd " + dir.path().string() +
                             " && surfaceCheck " + mesh.string() + "'");
  FoamVerdict s;
  s.log = r.out + r.err;
  s.closed = s.log.find("Surface is closed. All edges connected to two faces.") != std::string::npos;
  s.no_illegal = s.log.find("Surface has no illegal triangles.") != std::string::npos;
  return s;
}

}  // namespace meshprep::test
