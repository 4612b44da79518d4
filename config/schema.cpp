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

json vec3(const std::string& doc) {
  return {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}, {"description", doc}};
}

json positive(const std::string& doc) { return {{"type", "number"}, {"exclusiveMinimum", 0}, {"description", doc}}; }

json one_key(const std::string& key, const json& value, const std::string& doc) {
  return {{"type", "object"}, {"properties", {{key, value}}}, {"required", {key}}, {"additionalProperties", false},
          {"description", doc}};
}

json object_of(const json& props, const std::vector<std::string>& required) {
  return {{"type", "object"}, {"properties", props}, {"required", required}, {"additionalProperties", false}};
}

// A CSG node: an object with exactly one key, a primitive or an operation ($defs/csg_node).
json csg_node_schema() {
  const json node = {{"$ref", "#/$defs/csg_node"}};
  const json nodes = {{"type", "array"}, {"items", node}, {"minItems", 1}};
  const json point = vec3("point [x, y, z]");
  return {{"oneOf", json::array({
      one_key("sphere", object_of({{"center", point}, {"radius", positive("radius")}}, {"center", "radius"}), "sphere"),
      one_key("box", object_of({{"min", point}, {"max", point}}, {"min", "max"}), "axis-aligned box"),
      one_key("cylinder", object_of({{"a", point}, {"b", point}, {"radius", positive("radius")}}, {"a", "b", "radius"}),
              "capped cylinder from a to b"),
      one_key("capsule", object_of({{"a", point}, {"b", point}, {"radius", positive("radius")}}, {"a", "b", "radius"}),
              "points within radius of the segment ab"),
      one_key("torus", object_of({{"center", point}, {"axis", vec3("axis direction")},
                                  {"major_radius", positive("tube centre radius")},
                                  {"minor_radius", positive("tube radius")}},
                                 {"center", "axis", "major_radius", "minor_radius"}), "torus"),
      one_key("mesh", object_of({{"path", {{"type", "string"}, {"minLength", 1}}}}, {"path"}),
              "a closed triangle mesh, relative to the job file's folder"),
      one_key("union", nodes, "union of the nodes"),
      one_key("intersection", nodes, "intersection of the nodes"),
      one_key("difference", {{"type", "array"}, {"items", node}, {"minItems", 2}},
              "the first node minus all the others"),
      one_key("transform", object_of({{"translate", vec3("translation")},
                                      {"rotate_deg", vec3("rotation about x, then y, then z, degrees")},
                                      {"scale", {{"oneOf", json::array({positive("uniform scale"), vec3("per-axis scale")})}}},
                                      {"child", node}}, {"child"}), "the child, scaled, rotated, then translated"),
      one_key("milling",
              object_of({{"tool", object_of({{"type", {{"enum", {"ball", "flat"}}}},
                                             {"radius", positive("tool radius")},
                                             {"length", positive("tool length along +z from the tip")}},
                                            {"type", "radius", "length"})},
                         {"path", {{"type", "array"}, {"items", point}, {"minItems", 2},
                                   {"description", "tool-tip positions, a polyline"}}}},
                        {"tool", "path"}),
              "the volume swept by the tool along the path (subtract it from a work piece)")})}};
}

json input_schema() {
  const json volume = object_of(
      {{"path", {{"type", "string"}, {"minLength", 1}}},
       {"format", {{"enum", {"auto", "raw", "nrrd", "vtk"}}, {"default", "auto"}}},
       {"dims", {{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 2}}}, {"minItems", 3}, {"maxItems", 3},
                 {"description", "raw only: samples per axis (x fastest)"}}},
       {"spacing", vec3("raw only: sample spacing (default [1, 1, 1])")},
       {"origin", vec3("raw only: position of the first sample (default [0, 0, 0])")},
       {"type", {{"enum", {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"}}, {"default", "uint8"}}},
       {"endian", {{"enum", {"little", "big"}}, {"default", "little"}}},
       {"iso", {{"type", "number"}, {"description", "iso value"}}},
       {"inside", {{"enum", {"above", "below"}}, {"default", "above"}, {"description", "which side of iso is the solid"}}}},
      {"path", "iso"});
  return {{"description", "the input: a mesh path, a CSG solid (input.csg) or a sampled volume (input.volume); "
                          "CSG and volume inputs need an isosurface stage first"},
          {"oneOf", json::array({{{"type", "string"}, {"minLength", 1}},
                                 object_of({{"path", {{"type", "string"}, {"minLength", 1}}}}, {"path"}),
                                 object_of({{"csg", {{"$ref", "#/$defs/csg_node"}}}}, {"csg"}),
                                 object_of({{"volume", volume}}, {"volume"})})}};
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
       {{"mesh", {{"type", "string"},
                  {"description", "output mesh (.stl .obj .ply .off, optional .gz), relative to the output root; leave it out "
                                  "for a job that only measures"}}},
        {"report", {{"type", "string"},
                    {"description", "JSON quality report, relative to the output root; default <mesh stem>.report.json "
                                    "beside the mesh"}}},
        {"html", {{"type", "string"}, {"description", "self-contained HTML report, relative to the output root"}}},
        {"features", {{"type", "string"},
                      {"description", "feature lines of the output mesh: .eMesh (OpenFOAM edgeMesh, for snappyHexMesh), "
                                      ".obj polylines or .vtp polylines (ParaView); needs a features stage"}}},
        {"vtp", {{"type", "string"},
                 {"description", "the output mesh as VTK XML PolyData for ParaView, with cell arrays region, "
                                 "normal_deviation_deg, min_angle_deg, triangle_quality, feature_edges, self_intersecting "
                                 "(and blend after resample_blends), point arrays kmin/kmax and vertex_class where known, "
                                 "field data region_names"}}},
        {"format", {{"enum", {"auto", "stl", "stl_ascii", "obj", "ply", "off"}},
                    {"default", "auto"},
                    {"description", "mesh format; auto = from the extension; stl_ascii writes one solid per region"}}}}},
      {"anyOf", json::array({{{"required", {"mesh"}}}, {{"required", {"report"}}}})},
      {"additionalProperties", false}};
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"$id", "meshprep.job/1"},
          {"title", "meshprep job spec, version 1"},
          {"type", "object"},
          {"properties",
           {{"$schema", {{"type", "string"}}},
            {"version", {{"const", kJobVersion}}},
            {"name", {{"type", "string"}, {"description", "job name (default: the job file's stem)"}}},
            {"input", input_schema()},
            {"reference", path_schema("reference surface for deviation metrics, read as is (default: the input as read)")},
            {"stages", {{"type", "array"}, {"items", stage_schemas()}, {"description", "stages, run in this order"}}},
            {"quality", quality_schema()},
            {"output", output},
            {"gates", gates_schema()}}},
          {"required", {"version", "input", "stages", "output"}},
          {"additionalProperties", false},
          {"$defs", {{"csg_node", csg_node_schema()}}}};
}

}  // namespace meshprep::config
