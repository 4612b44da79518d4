// Tables of every stage's parameters (and of the report's own), read from the job's JSON.
// Ranges here are the ones documented in the Params structs in pipeline/.
#include "config/stages.h"

#include "config/param_table.h"

#include <limits>

namespace meshprep::config {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const ParamTable<CleanParams>& clean_table() {
  static const ParamTable<CleanParams> t = [] {
    ParamTable<CleanParams> p;
    p.number("weld_tolerance", &CleanParams::weld_tolerance, 0, kInf,
             "absolute weld distance in input units; 0 = use weld_tolerance_rel (default 0)")
        .number("weld_tolerance_rel", &CleanParams::weld_tolerance_rel, 0, 0.1,
                "weld distance as a fraction of the bounding-box diagonal, used when weld_tolerance is 0; "
                "0 welds only bit-identical points (default 1e-6)")
        .flag("remove_duplicate_faces", &CleanParams::remove_duplicate_faces,
              "remove faces repeating an earlier face's vertices, in either orientation (default true)")
        .flag("remove_degenerate_faces", &CleanParams::remove_degenerate_faces,
              "remove needles by collapses and caps by flips, Botsch & Kobbelt 2001b (default true)")
        .number("degenerate_angle_deg", &CleanParams::degenerate_angle_deg, 0, 30,
                "a face whose smallest angle is below this is degenerate, degrees (default 0.5)")
        .number("degenerate_max_change_rel", &CleanParams::degenerate_max_change_rel, 0, 1,
                "largest geometric change of a repair, fraction of the bbox diagonal (default 1e-3)")
        .integer("degenerate_max_passes", &CleanParams::degenerate_max_passes, 1, 1000,
                 "passes of the degenerate-face repair (default 10)")
        .flag("split_nonmanifold", &CleanParams::split_nonmanifold,
              "report non-manifold splits (they are always made when the mesh is built) (default true)")
        .flag("orient", &CleanParams::orient,
              "orient every component consistently, closed ones outward (default true)")
        .count("min_component_faces", &CleanParams::min_component_faces, 0, 1e12,
               "drop components with fewer faces (default 0: keep all)")
        .number("min_component_area_rel", &CleanParams::min_component_area_rel, 0, 1,
                "drop components below this fraction of the total area (default 0)")
        .flag("fill_holes", &CleanParams::fill_holes, "fill boundary loops up to max_hole_edges (default false)")
        .count("max_hole_edges", &CleanParams::max_hole_edges, 3, 1e9, "largest hole filled, in edges (default 100)");
    return p;
  }();
  return t;
}

const ParamTable<QualityParams>& quality_table() {
  static const ParamTable<QualityParams> t = [] {
    ParamTable<QualityParams> p;
    p.number("feature_angle_deg", &QualityParams::feature_angle_deg, 0, 180,
             "edges whose normal jump exceeds this are feature edges in the report, unless a features "
             "stage marked them; OpenFOAM's includedAngle is 180 minus this (default 30)")
        .number("flat_angle_deg", &QualityParams::flat_angle_deg, 0, 180,
                "reference faces whose edges all bend less than this count as flat, else blend (default 1)")
        .integer("samples_per_face", &QualityParams::samples_per_face, 1, 64,
                 "sample points per face for normal deviation and distance (default 7)")
        .flag("self_intersections", &QualityParams::self_intersections,
              "check face pairs for self-intersections (default true)")
        .number("histogram_bin_deg", &QualityParams::histogram_bin_deg, 0.01, 45,
                "bin width of the angle histograms, degrees (default 1)", true);
    return p;
  }();
  return t;
}

struct StageType {
  StageInfo info;
  // Reads the parameters into a StageParams holding this type's Params.
  void (*read)(const json&, const std::string&, StageParams&, Diagnostics&);
  json (*schema)();
};

template <class P>
void read_with(const ParamTable<P>& table, const json& obj, const std::string& at, StageParams& out, Diagnostics& diag) {
  P params{};
  table.read(obj, at, params, diag, {"type"});
  out = params;
}

const std::vector<StageType>& stage_types() {
  static const std::vector<StageType> types = {
      {{"clean",
        "weld, remove duplicate and degenerate faces, split non-manifold edges and vertices, orient, drop small "
        "components, optionally fill holes"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(clean_table(), o, at, out, d); },
       [] { return clean_table().schema_properties(); }},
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
  quality_table().read(obj, pointer, out, diag);
}

json quality_schema() {
  return {{"type", "object"},
          {"description", "parameters of the quality report"},
          {"properties", quality_table().schema_properties()},
          {"additionalProperties", false}};
}

}  // namespace meshprep::config
