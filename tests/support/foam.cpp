#include "tests/support/foam.h"

#include "tests/support/process.h"

#include <cstdlib>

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
  auto number_after = [&](const std::string& key) -> double {
    const std::size_t at = s.log.find(key);
    if (at == std::string::npos) return -1;
    return std::strtod(s.log.c_str() + at + key.size(), nullptr);
  };
  if (s.closed) {
    s.one_face_edges = s.multi_face_edges = 0;
  } else {
    s.one_face_edges = static_cast<long long>(number_after("connected to one face :"));
    s.multi_face_edges = static_cast<long long>(number_after("connected to >2 faces :"));
  }
  s.parts = static_cast<long long>(number_after("Number of unconnected parts :"));
  s.zones = static_cast<long long>(number_after("Number of zones (connected area with consistent normal) :"));
  // "    min 1.77967e-08 for triangle 11471" (the first "min" after the quality histogram)
  if (const std::size_t q = s.log.find("Triangle quality"); q != std::string::npos)
    if (const std::size_t at = s.log.find("min ", q); at != std::string::npos) s.min_quality = std::strtod(s.log.c_str() + at + 4, nullptr);
  return s;
}

}  // namespace meshprep::test
