#include "service/solid_input.h"

#include "io/mesh_io.h"
#include "io/volume_io.h"
#include "pipeline/csg.h"
#include "service/sha256.h"

#include "pipeline/core/timer.h"

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void require_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error(ExitCode::InvalidInput, path.string(), "no such file (or not a regular file)");
}

json volume_info(const Volume& v) {
  const auto [lo, hi] = volume_bounds(v);
  return {{"dims", v.dims},
          {"spacing", {v.spacing[0], v.spacing[1], v.spacing[2]}},
          {"origin", {v.origin[0], v.origin[1], v.origin[2]}},
          {"bbox_min", {lo[0], lo[1], lo[2]}},
          {"bbox_max", {hi[0], hi[1], hi[2]}}};
}

// The input part of the job hash for a CSG: one digest over its mesh files' digests, in order;
// "" when it names no file.
std::string combined_digest(const std::vector<std::string>& digests) {
  if (digests.empty()) return "";
  Sha256 sha;
  for (const auto& d : digests) sha.update(d);
  return sha.hex();
}

}  // namespace

bool has_solid_input(const config::JobSpec& spec) { return spec.csg || spec.volume; }

std::string input_sha256(const config::JobSpec& spec) {
  if (spec.csg) {
    std::vector<std::string> digests;
    csg::for_each_mesh(spec.csg->root, [&](const csg::MeshSolid& m) { digests.push_back(sha256_file(m.path)); });
    return combined_digest(digests);
  }
  return sha256_file(spec.volume ? spec.volume->path : spec.input);
}

SolidInput load_solid(const config::JobSpec& spec, Context& ctx) {
  const Timer timer;
  SolidInput out;
  if (spec.csg) {
    auto tree = std::make_shared<CsgTree>(*spec.csg);
    std::size_t primitives = 0;
    csg::for_each_node(tree->root, [&](const csg::Node& node) {
      const bool operation = std::holds_alternative<csg::Union>(node.v) || std::holds_alternative<csg::Intersection>(node.v) ||
                             std::holds_alternative<csg::Difference>(node.v) || std::holds_alternative<csg::Transform>(node.v);
      if (!operation) ++primitives;
    });
    json meshes = json::array();
    std::vector<std::string> digests;
    csg::for_each_mesh(tree->root, [&](csg::MeshSolid& m) {
      const fs::path path(m.path);
      require_file(path);
      io::ReadInfo read;
      m.soup = std::make_shared<TriangleSoup>(io::read_mesh(path, {}, &read));
      digests.push_back(sha256_file(path));
      meshes.push_back({{"path", m.path}, {"triangles", read.triangles}, {"sha256", digests.back()}});
    });
    const auto [lo, hi] = csg_bounds(*tree);
    out.csg = std::move(tree);
    out.info = {{"kind", "csg"},
                {"primitives", primitives},
                {"meshes", meshes},
                {"bbox_min", {lo[0], lo[1], lo[2]}},
                {"bbox_max", {hi[0], hi[1], hi[2]}}};
    out.sha256 = combined_digest(digests);
  } else if (spec.volume) {
    const config::VolumeInputSpec& vs = *spec.volume;
    require_file(vs.path);
    Volume volume;
    if (vs.format == "raw") {
      io::VoxelType type{};
      io::Endian endian{};
      io::parse_voxel_type(vs.type, type);
      io::parse_endian(vs.endian, endian);
      volume = io::read_volume_raw(vs.path, vs.dims, Vec3(vs.spacing[0], vs.spacing[1], vs.spacing[2]),
                                   Vec3(vs.origin[0], vs.origin[1], vs.origin[2]), type, endian);
    } else {
      volume = io::read_volume(vs.path);
    }
    out.sha256 = sha256_file(vs.path);
    out.iso = vs.iso;
    out.inside_above = vs.inside_above;
    out.info = volume_info(volume);
    out.info["kind"] = "volume";
    out.info["path"] = vs.path.string();
    out.info["volume_format"] = vs.format;
    out.info["iso"] = vs.iso;
    out.info["inside"] = vs.inside_above ? "above" : "below";
    out.info["sha256"] = out.sha256;
    out.volume = std::make_shared<Volume>(std::move(volume));
  } else {
    throw Error(ExitCode::Processing, "input", "the job has no CSG or volume input");
  }
  out.info["time_s"] = timer.elapsed_s();
  ctx.log().info("read {} input in {:.3f} s", out.info["kind"].get<std::string>(), out.info["time_s"].get<double>());
  return out;
}

}  // namespace meshprep::service
