// Reading an input mesh for a job or a report: file → soup (io/) → halfedge mesh, with what was
// found recorded for the report (format, counts, build statistics, SHA-256 of the bytes).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace meshprep::service {

struct LoadedMesh {
  Mesh mesh;
  nlohmann::json info;  // path, format, binary, gzip, bytes, sha256, triangles, vertices, regions, build{...}
};

LoadedMesh load_mesh(const std::filesystem::path& path, Context& ctx);

}  // namespace meshprep::service
