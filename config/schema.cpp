// The job spec's JSON Schema, generated from the parser's own tables (stages, quality, gates)
// so that what editors and CI linters check is exactly what `meshprep validate` accepts.
#include "config/job_spec.h"

namespace meshprep::config {

using nlohmann::json;

namespace {
json path_schema(const std::string& doc) {
  return {{"description", doc},
          {"oneOf", json::array({{{"type", "string"}, {"minLength", 1}},
                                 {{"type", "object"},
                                  {"properties", {{"path", {{"type", "string"}, {"minLength", 1}}}}},
                                  {"required", {"path"}},
                                  {"additionalProperties", false}}})}};
}

json gates_schema() {
  json props = json::object();
  for (const auto& g : gate_catalogue()) {
    if (g.kind == Gate::Kind::True)
      props[g.name] = {{"type", "boolean"}, {"description", "report value " + g.pointer + " must be true"}};
    else
      props[g.name] = {{"type", "number"},
                       {"description", "report value " + g.pointer + (g.kind == Gate::Kind::Max ? " <= limit" : " >= limit")}};
  }
  return {{"type", "object"}, {"properties", props}, {"additionalProperties", false},
          {"description", "Quality gates: a failed gate gives exit code 1 (outputs are still written)"}};
}
}  // namespace

json job_schema() {
  const json output = {
      {"type", "object"},
      {"properties",
       {{"mesh", {{"type", "string"}, {"description", "output mesh (.stl .obj .ply .off, optional .gz), relative to the output root"}}},
        {"report", {{"type", "string"}, {"description", "JSON quality report, relative to the output root"}}},
        {"html", {{"type", "string"}, {"description", "self-contained HTML report, relative to the output root"}}},
        {"features", {{"type", "string"},
                      {"description", "feature lines of the output mesh: .eMesh (OpenFOAM edgeMesh, for snappyHexMesh) "
                                      "or .obj polylines; needs a features stage"}}},
        {"format", {{"enum", {"auto", "stl", "stl_ascii", "obj", "ply", "off"}},
                    {"default", "auto"},
                    {"description", "mesh format; auto = from the extension; stl_ascii writes one solid per region"}}}}},
      {"required", {"mesh", "report"}},
      {"additionalProperties", false}};
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"$id", "meshprep.job/1"},
          {"title", "meshprep job spec, version 1"},
          {"type", "object"},
          {"properties",
           {{"$schema", {{"type", "string"}}},
            {"version", {{"const", kJobVersion}}},
            {"name", {{"type", "string"}, {"description", "job name (default: the job file's stem)"}}},
            {"input", path_schema("input mesh, relative to the job file's folder")},
            {"reference", path_schema("reference surface for deviation metrics (default: the cleaned input)")},
            {"stages", {{"type", "array"}, {"items", stage_schemas()}, {"description", "stages, run in this order"}}},
            {"quality", quality_schema()},
            {"output", output},
            {"gates", gates_schema()}}},
          {"required", {"version", "input", "stages", "output"}},
          {"additionalProperties", false}};
}

}  // namespace meshprep::config
