// The stage registry: each JSON `type` with the parameter table its stage declares in pipeline/
// (clean_param_table(), ...); reading, checking and the schema all go through that table.
#include "config/stages.h"

#include "config/detail/param_table.h"
#include "config/fishbones.h"

#include <limits>

namespace meshprep::config {

using nlohmann::json;

namespace {

struct StageType {
  StageInfo info;
  // Reads the parameters into a StageParams holding this type's Params.
  void (*read)(const json&, const std::string&, StageParams&, Diagnostics&);
  json (*schema)();
};

template <class P>
void read_with(const ParamTable<P>& table, const json& obj, const std::string& at, StageParams& out, Diagnostics& diag) {
  P params{};
  read_params(table, obj, at, params, diag, {"type"});
  out = params;
}

const std::vector<StageType>& stage_types() {
  static const std::vector<StageType> types = {
      {{"clean",
        "weld, remove duplicate and degenerate faces, split non-manifold edges and vertices, orient, drop small "
        "components, optionally fill holes"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(clean_param_table(), o, at, out, d); },
       [] { return schema_properties(clean_param_table()); }},
      {{"features",
        "feature edges by dihedral-angle band plus boundaries and region borders, corners, chained feature lines "
        "with ids, short-line trimming, robust mode for noisy scans, principal curvatures and directions"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(features_param_table(), o, at, out, d); },
       [] { return schema_properties(features_param_table()); }},
      {{"decimate",
        "quadric edge collapse (Garland & Heckbert 1997) in ranked passes over independent sets; features locked or "
        "collapsed only along their line, corners fixed; distance, normal and quality bounds enforced; never flips"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(decimate_param_table(), o, at, out, d); },
       [] { return schema_properties(decimate_param_table()); }},
      {{"resample_blends",
        "blends (strips where |kmin| << |kmax|) found automatically and resampled along their principal directions "
        "(Botsch & Kobbelt 2001a): a fishbone of ribs with the same n-gon profile each, quads with one diagonal "
        "direction, stitched to the rims; needs features with curvature first; a later remesh keeps the strips"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) {
         ResampleBlendsParams p{};
         const json spelled = profile_objects_spelled_out(o, at, d);  // "profile": {"radius": r}
         read_params(resample_blends_param_table(), spelled, at, p, d, {"type", "fishbones"});
         if (const auto it = spelled.find("fishbones"); it != spelled.end()) read_fishbones(*it, at + "/fishbones", p.fishbones, d);
         out = p;
       },
       [] {
         json props = schema_properties(resample_blends_param_table());
         props["profile"] = profile_schema(props["profile"]);
         props["fishbones"] = fishbones_schema();
         return props;
       }},
      {{"remesh",
        "feature-sensitive isotropic or curvature-adaptive remeshing (Botsch & Kobbelt 2004): split, collapse, "
        "flip to valence 6, tangential relaxation, projection; features slide along their lines, corners fixed; "
        "chamfered sharp edges recovered"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(remesh_param_table(), o, at, out, d); },
       [] { return schema_properties(remesh_param_table()); }},
      {{"isosurface",
        "a CSG or volume input into a closed, manifold mesh by Extended Marching Cubes (Kobbelt et al. 2001) on exact "
        "Hermite data: feature points on sharp edges and corners; must be the first stage"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(isosurface_stage_param_table(), o, at, out, d); },
       [] { return schema_properties(isosurface_stage_param_table()); }},
      {{"wrap",
        "the current mesh, however dirty (holes, self-intersections, overlaps), into one closed, manifold surface "
        "that keeps sharp edges: tri-dexels by triangle projection with a three-axis inside vote, then Extended "
        "Marching Cubes"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(wrap_param_table(), o, at, out, d); },
       [] { return schema_properties(wrap_param_table()); }},
  };
  return types;
}

}  // namespace

const std::vector<StageInfo>& stage_catalogue() {
  static const std::vector<StageInfo> infos = [] {
    std::vector<StageInfo> v;
    for (const auto& t : stage_types()) v.push_back(t.info);
    return v;
  }();
  return infos;
}

bool parse_stage(const json& obj, const std::string& pointer, StageSpec& out, Diagnostics& diag) {
  if (!obj.is_object()) {
    diag.error(pointer, "a stage must be an object {\"type\": ...}, not " + type_name(obj));
    return false;
  }
  const auto type = obj.find("type");
  if (type == obj.end()) {
    diag.error(pointer, "missing required key 'type'");
    return false;
  }
  if (!type->is_string()) {
    diag.error(pointer + "/type", "must be a string, not " + type_name(*type));
    return false;
  }
  std::vector<std::string> names;
  for (const auto& t : stage_types()) {
    names.push_back(t.info.type);
    if (t.info.type != type->get<std::string>()) continue;
    out.type = t.info.type;
    out.pointer = pointer;
    const std::size_t before = diag.items().size();
    t.read(obj, pointer, out.params, diag);
    return diag.items().size() == before;
  }
  diag.unknown_value(pointer + "/type", type->get<std::string>(), names);
  return false;
}

json stage_schemas() {
  json one_of = json::array();
  for (const auto& t : stage_types()) {
    json props = t.schema();
    props["type"] = {{"const", t.info.type}};
    one_of.push_back({{"type", "object"},
                      {"description", t.info.doc},
                      {"properties", props},
                      {"required", {"type"}},
                      {"additionalProperties", false}});
  }
  return {{"oneOf", one_of}};
}

void parse_quality(const json& obj, const std::string& pointer, QualityParams& out, Diagnostics& diag) {
  read_params(quality_param_table(), obj, pointer, out, diag);
}

json quality_schema() {
  return {{"type", "object"},
          {"description", "parameters of the quality report"},
          {"properties", schema_properties(quality_param_table())},
          {"additionalProperties", false}};
}

}  // namespace meshprep::config
