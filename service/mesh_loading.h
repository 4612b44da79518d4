// Reading an input mesh for a job or a report: file → soup (io/) → halfedge mesh, with what was
// found recorded for the report (format, counts, build statistics, SHA-256 of the bytes).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>

namespace meshprep {
class ReferenceSurface;
}

namespace meshprep::service {

struct LoadedMesh {
  Mesh mesh;
  nlohmann::json info;  // path, format, binary, gzip, bytes, sha256, triangles, vertices, regions, build{...}
  TriangleSoup soup;    // the triangles as read, bit-identical vertices merged (the mesh was built from it)
};

LoadedMesh load_mesh(const std::filesystem::path& path, Context& ctx);

// The surface as read, from loaded.soup (moved out): bit-identical vertices merged and nothing
// else, so a report against it measures every stage, clean included. A job's default reference.
std::shared_ptr<const ReferenceSurface> take_surface_as_read(LoadedMesh& loaded);

}  // namespace meshprep::service
