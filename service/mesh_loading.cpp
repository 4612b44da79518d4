#include "service/mesh_loading.h"

#include "io/mesh_io.h"
#include "pipeline/core/text.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "service/sha256.h"

namespace meshprep::service {

LoadedMesh load_mesh(const std::filesystem::path& path, Context& ctx) {
  const Timer timer;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(ExitCode::InvalidInput, path.string(), "no such file (or not a regular file)");
  io::ReadInfo read;
  TriangleSoup soup = io::read_mesh(path, {}, &read);
  const std::string sha = sha256_file(path);
  BuildStats build;
  LoadedMesh out{build_mesh(soup, &build), {}, {}};
  const double dt = timer.elapsed_s();
  out.info = {{"path", escape_invalid_utf8(path.string())},
              {"format", read.format},
              {"binary", read.binary},
              {"gzip", read.gzip},
              {"bytes", std::filesystem::file_size(path, ec)},
              {"sha256", sha},
              {"triangles", read.triangles},
              {"vertices", read.vertices},
              {"polygons_triangulated", read.polygons_triangulated},
              {"vertices_welded_exact", read.vertices_welded},
              {"regions", read.regions},
              {"region_names", soup.region_names},
              {"region_names_from_latin1", read.names_from_latin1},
              {"build", {{"faces_in", build.faces_in},
                         {"faces_added", build.faces_added},
                         {"invalid_faces_skipped", build.invalid_faces_skipped},
                         {"nonmanifold_edges", build.nonmanifold_edges},
                         {"vertices_split", build.vertices_split},
                         {"faces_isolated", build.faces_isolated}}},
              {"time_s", dt}};
  ctx.log().info("read {}: {} {} triangles, {} vertices, {} regions in {:.3f} s", path.string(), read.format,
                 read.triangles, read.vertices, read.regions, dt);
  if (build.nonmanifold_edges || build.invalid_faces_skipped || build.faces_isolated)
    ctx.log().info("built halfedge mesh: {} non-manifold edges split ({} vertex copies), {} invalid faces skipped",
                   build.nonmanifold_edges, build.vertices_split, build.invalid_faces_skipped);
  out.soup = std::move(soup);
  return out;
}

std::shared_ptr<const ReferenceSurface> take_surface_as_read(LoadedMesh& loaded) {
  auto surface = std::make_shared<const ReferenceSurface>(std::move(loaded.soup.positions), std::move(loaded.soup.triangles));
  loaded.soup = {};
  return surface;
}

}  // namespace meshprep::service
