// Job-spec parsing and validation: every problem reported with its JSON Pointer, unknown keys
// with a did-you-mean, ranges and types checked, paths resolved and kept inside the output root,
// hostile documents (deep nesting, oversize) refused cleanly.
#include "config/job_spec.h"
#include "pipeline/csg_tree.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using meshprep::config::Diagnostics;
using meshprep::config::JobSpec;
using meshprep::config::JobSpecError;
using meshprep::config::parse_job;

namespace {

const fs::path kJob = fs::path("/jobs/car/job.json");

std::string minimal(const std::string& stages = "[]", const std::string& extra = "") {
  return R"({"version": 1, "input": {"path": "body.stl"}, "stages": )" + stages +
         R"(, "output": {"mesh": "out/body.stl", "report": "out/report.json"})" + extra + "}";
}

// The diagnostics of an invalid job (fails the test if the job parses).
Diagnostics errors_of(const std::string& text, const fs::path& job = kJob) {
  try {
    parse_job(text, job);
  } catch (const JobSpecError& e) {
    EXPECT_EQ(e.code(), meshprep::ExitCode::InvalidJob);
    return e.diagnostics();
  }
  ADD_FAILURE() << "job parsed but should not have: " << text.substr(0, 200);
  return {};
}

bool has(const Diagnostics& d, const std::string& pointer, const std::string& fragment) {
  for (const auto& item : d.items())
    if (item.pointer == pointer && item.message.find(fragment) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(JobSpec, MinimalJobParsesAndResolvesPaths) {
  const JobSpec spec = parse_job(minimal(), kJob);
  EXPECT_EQ(spec.version, 1);
  EXPECT_EQ(spec.name, "job");  // the job file's stem
  EXPECT_EQ(spec.input, fs::path("/jobs/car/body.stl"));
  EXPECT_EQ(spec.output.mesh, fs::path("/jobs/car/out/body.stl"));
  EXPECT_EQ(spec.output.report, fs::path("/jobs/car/out/report.json"));
  EXPECT_FALSE(spec.output.html);
  EXPECT_TRUE(spec.stages.empty());
  EXPECT_FALSE(spec.canonical_json.empty());
}

TEST(JobSpec, CanonicalJsonIgnoresKeyOrderAndWhitespace) {
  const JobSpec a = parse_job(minimal(), kJob);
  const JobSpec b = parse_job(R"({"output": {"report": "out/report.json", "mesh": "out/body.stl"},
      "stages": [], "input": {"path": "body.stl"},   "version": 1})", kJob);
  EXPECT_EQ(a.canonical_json, b.canonical_json);
}

TEST(JobSpec, CleanStageParamsAreRead) {
  const JobSpec spec = parse_job(
      minimal(R"([{"type": "clean", "weld_tolerance": 0.01, "min_component_faces": 20, "fill_holes": true}])"), kJob);
  ASSERT_EQ(spec.stages.size(), 1u);
  EXPECT_EQ(spec.stages[0].type, "clean");
  EXPECT_EQ(spec.stages[0].pointer, "/stages/0");
  const auto& p = std::get<meshprep::CleanParams>(spec.stages[0].params);
  EXPECT_DOUBLE_EQ(p.weld_tolerance, 0.01);
  EXPECT_EQ(p.min_component_faces, 20u);
  EXPECT_TRUE(p.fill_holes);
}

TEST(JobSpec, EveryErrorIsReportedWithItsPointer) {
  const Diagnostics d = errors_of(
      R"({"version": 1, "input": {"path": "a.stl"}, "output": {"mesh": "m.stl", "report": "r.json"},
          "stages": [{"type": "clean"}, {"type": "clean", "weld_tolerance": -1},
                     {"type": "clean", "fill_holes": "yes"}, {"type": "cleen"}, {"weld_tolerance": 1}]})");
  EXPECT_TRUE(has(d, "/stages/1/weld_tolerance", "must be >= 0")) << d.summary();
  EXPECT_TRUE(has(d, "/stages/2/fill_holes", "must be true or false")) << d.summary();
  EXPECT_TRUE(has(d, "/stages/3/type", "did you mean 'clean'")) << d.summary();
  EXPECT_TRUE(has(d, "/stages/4", "missing required key 'type'")) << d.summary();
  EXPECT_EQ(d.items().size(), 4u) << d.summary();
}

TEST(JobSpec, UnknownKeysGetDidYouMean) {
  Diagnostics d = errors_of(minimal(R"([{"type": "clean", "weld_tolerence": 0.1}])"));
  EXPECT_TRUE(has(d, "/stages/0/weld_tolerence", "did you mean 'weld_tolerance'")) << d.summary();
  d = errors_of(minimal("[]", R"(, "gatez": {})"));
  EXPECT_TRUE(has(d, "/gatez", "did you mean 'gates'")) << d.summary();
  d = errors_of(minimal("[]", R"(, "gates": {"min_angle": 20})"));
  EXPECT_TRUE(has(d, "/gates/min_angle", "did you mean 'min_angle_deg'")) << d.summary();
}

TEST(JobSpec, MissingAndMistypedTopLevelKeys) {
  Diagnostics d = errors_of(R"({"input": 3, "stages": {}, "version": "1"})");
  EXPECT_TRUE(has(d, "/input", "must be a path or an object")) << d.summary();
  EXPECT_TRUE(has(d, "/stages", "must be an array")) << d.summary();
  EXPECT_TRUE(has(d, "/version", "must be an integer")) << d.summary();
  EXPECT_TRUE(has(d, "", "missing required key 'output'")) << d.summary();
  d = errors_of(R"([1, 2])");
  EXPECT_TRUE(has(d, "", "must be a JSON object")) << d.summary();
  d = errors_of(minimal().replace(minimal().find("\"version\": 1"), 12, "\"version\": 7"));
  EXPECT_TRUE(has(d, "/version", "unsupported version 7")) << d.summary();
}

TEST(JobSpec, SyntaxErrorsGiveLineAndColumn) {
  const Diagnostics d = errors_of("{\n  \"version\": 1,\n  \"input\": [\n}");
  ASSERT_EQ(d.items().size(), 1u);
  EXPECT_NE(d.items()[0].message.find("line 4"), std::string::npos) << d.summary();
}

TEST(JobSpec, OutputPathsThatLeaveTheRootAreRefused) {
  for (const char* bad : {"../x.stl", "out/../../x.stl", "/tmp/x.stl", "/jobs/carx/x.stl", "."}) {
    const std::string text = R"({"version": 1, "input": "a.stl", "stages": [], "output": {"mesh": ")" +
                             std::string(bad) + R"(", "report": "r.json"}})";
    const Diagnostics d = errors_of(text);
    EXPECT_TRUE(has(d, "/output/mesh", "leaves the output root")) << bad << ": " << d.summary();
  }
  // Inside the root, also when spelled absolutely.
  const JobSpec ok = parse_job(R"({"version": 1, "input": "a.stl", "stages": [],
      "output": {"mesh": "/jobs/car/deep/x.stl", "report": "./r.json"}})", kJob);
  EXPECT_EQ(ok.output.mesh, fs::path("/jobs/car/deep/x.stl"));
  // --output-dir moves the root.
  meshprep::config::ParseOptions opts;
  opts.output_dir = "/results/nightly";
  const JobSpec moved = parse_job(minimal(), kJob, opts);
  EXPECT_EQ(moved.output.mesh, fs::path("/results/nightly/out/body.stl"));
  EXPECT_EQ(moved.input, fs::path("/jobs/car/body.stl"));  // inputs stay relative to the job
}

TEST(JobSpec, SymlinkOutOfTheRootIsRefused) {
  const fs::path dir = fs::temp_directory_path() / "meshprep_config_symlink";
  fs::remove_all(dir);
  fs::create_directories(dir / "root");
  fs::create_symlink(fs::temp_directory_path(), dir / "root" / "escape");
  const Diagnostics d = errors_of(
      R"({"version": 1, "input": "a.stl", "stages": [], "output": {"mesh": "escape/x.stl", "report": "r.json"}})",
      dir / "root" / "job.json");
  EXPECT_TRUE(has(d, "/output/mesh", "leaves the output root")) << d.summary();
  fs::remove_all(dir);
}

TEST(JobSpec, OutputFormatAndExtensionsAreChecked) {
  Diagnostics d = errors_of(R"({"version": 1, "input": "a.stl", "stages": [],
      "output": {"mesh": "m.step", "report": "r.json", "format": "stp"}})");
  EXPECT_TRUE(has(d, "/output/mesh", "extension")) << d.summary();
  EXPECT_TRUE(has(d, "/output/format", "unknown value 'stp' (did you mean 'stl'?)")) << d.summary();
  d = errors_of(R"({"version": 1, "input": "a.stl", "stages": [],
      "output": {"mesh": "m.obj", "report": "r.json", "format": "stl_ascii"}})");
  EXPECT_TRUE(has(d, "/output/format", "does not match")) << d.summary();
  d = errors_of(R"({"version": 1, "input": "a.stl", "stages": [], "output": {"mesh": "m.stl", "report": "m.stl"}})");
  EXPECT_TRUE(has(d, "/output/report", "same file")) << d.summary();
}

TEST(JobSpec, GatesAreTyped) {
  const JobSpec spec = parse_job(minimal("[]", R"(, "gates": {"closed": true, "manifold": false,
      "min_angle_deg": 20, "max_normal_deviation_p95_deg": 2.5})"), kJob);
  ASSERT_EQ(spec.gates.size(), 3u);  // "manifold": false asks for nothing
  bool saw_min_angle = false;
  for (const auto& g : spec.gates)
    if (g.name == "min_angle_deg") {
      saw_min_angle = true;
      EXPECT_EQ(g.kind, meshprep::config::Gate::Kind::Min);
      EXPECT_EQ(g.limit, 20);
      EXPECT_EQ(g.pointer, "/triangle_quality/min_angle_deg");
    }
  EXPECT_TRUE(saw_min_angle);
  const Diagnostics d = errors_of(minimal("[]", R"(, "gates": {"closed": 1, "min_angle_deg": "20"})"));
  EXPECT_TRUE(has(d, "/gates/closed", "must be true or false")) << d.summary();
  EXPECT_TRUE(has(d, "/gates/min_angle_deg", "must be a number")) << d.summary();
}

TEST(JobSpec, HostileDocumentsAreRefusedCheaply) {
  // 100k-deep nesting: refused by the pre-scan, no recursion, no crash.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  Diagnostics d = errors_of(deep);
  EXPECT_TRUE(has(d, "", "nested deeper than 64")) << d.summary();
  // Over the size cap.
  const std::string big = minimal("[]", R"(, "name": ")" + std::string(2 << 20, 'x') + "\"");
  d = errors_of(big);
  EXPECT_TRUE(has(d, "", "limit is")) << d.summary();
  // Brackets inside strings do not count as nesting.
  const JobSpec spec = parse_job(minimal("[]", R"(, "name": ")" + std::string(1000, '[') + "\""), kJob);
  EXPECT_EQ(spec.name.size(), 1000u);
  // A number literal that overflows a double (found by the job-parser fuzzer).
  d = errors_of(R"({"version": 1, "name": 2222e2222222222222222})");
  EXPECT_FALSE(d.ok());
  EXPECT_NE(d.summary().find("overflow"), std::string::npos) << d.summary();
  // Not UTF-8, NUL bytes, empty document.
  for (std::string text : {std::string("{\"name\": \"\xff\xfe\"}"), std::string("{\"a\"\0:1}", 9), std::string()}) {
    d = errors_of(text);
    EXPECT_FALSE(d.ok());
  }
}

TEST(JobSpec, LoadJobReportsUnreadableFiles) {
  try {
    meshprep::config::load_job("/nonexistent/job.json");
    FAIL();
  } catch (const meshprep::Error& e) {
    EXPECT_EQ(e.code(), meshprep::ExitCode::InvalidJob);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/job.json"), std::string::npos);
  }
}

TEST(JobSchema, DescribesEveryStageParameterWithDefaults) {
  const auto schema = meshprep::config::job_schema();
  EXPECT_EQ(schema["$id"], "meshprep.job/1");
  const auto& stages = schema["properties"]["stages"]["items"];
  const std::string dump = stages.dump();
  EXPECT_NE(dump.find("weld_tolerance_rel"), std::string::npos);
  EXPECT_NE(dump.find("\"default\""), std::string::npos);
  EXPECT_TRUE(schema["properties"]["gates"]["properties"].contains("max_normal_deviation_p95_deg"));
}

TEST(JobSchema, ShippedSchemaFileMatchesTheParser) {
  const fs::path shipped = fs::path(MESHPREP_TEST_DATA).parent_path().parent_path() / "config" / "job.schema.json";
  std::ifstream in(shipped);
  ASSERT_TRUE(in) << shipped;
  const auto file = nlohmann::json::parse(in);
  EXPECT_EQ(file, meshprep::config::job_schema())
      << "config/job.schema.json is stale: regenerate with `meshprep schema job > config/job.schema.json`";
}

// Solid inputs: a CSG tree or a sampled volume, turned into a mesh by a leading isosurface stage.
static std::string solid_job(const std::string& input, const std::string& stages) {
  return R"({"version": 1, "input": )" + input + R"(, "stages": )" + stages +
         R"(, "output": {"mesh": "out/part.stl", "report": "out/report.json"}})";
}

TEST(JobSpec, CsgInputWithIsosurfaceStageParses) {
  const JobSpec spec = parse_job(
      solid_job(R"({"csg": {"difference": [{"box": {"min": [0,0,0], "max": [2,2,1]}},
                                         {"cylinder": {"a": [1,1,-1], "b": [1,1,2], "radius": 0.4}},
                                         {"mesh": {"path": "tool.stl"}}]}})",
                R"([{"type": "isosurface", "resolution": 96, "feature_angle_deg": 25}, {"type": "remesh"}])"),
      kJob);
  ASSERT_TRUE(spec.csg);
  EXPECT_TRUE(spec.input.empty());
  ASSERT_EQ(spec.stages.size(), 2u);
  const auto& iso = std::get<meshprep::IsosurfaceStageParams>(spec.stages[0].params);
  EXPECT_EQ(iso.resolution, 96);
  EXPECT_EQ(iso.feature_angle_deg, 25);
  // A mesh primitive's path is resolved against the job's folder.
  std::string mesh_path;
  meshprep::csg::for_each_mesh(spec.csg->root, [&](const meshprep::csg::MeshSolid& m) { mesh_path = m.path; });
  EXPECT_EQ(mesh_path, "/jobs/car/tool.stl");
}

TEST(JobSpec, BadCsgIsRefusedWithPointers) {
  const Diagnostics d = errors_of(solid_job(
      R"({"csg": {"union": [{"sphre": {"center": [0,0,0], "radius": 1}},
                            {"sphere": {"center": [0,0,0], "radius": -1}}]}})",
      R"([{"type": "isosurface", "resolution": 5000}])"));
  EXPECT_TRUE(has(d, "/input/csg/union/0/sphre", "did you mean 'sphere'")) << d.summary();
  EXPECT_TRUE(has(d, "/input/csg/union/1/sphere/radius", "")) << d.summary();
  EXPECT_TRUE(has(d, "/stages/0/resolution", "")) << d.summary();
}

TEST(JobSpec, SolidInputsNeedALeadingIsosurfaceStage) {
  const std::string csg = R"({"csg": {"sphere": {"center": [0,0,0], "radius": 1}}})";
  EXPECT_TRUE(has(errors_of(solid_job(csg, R"([{"type": "remesh"}])")), "/stages", "isosurface"));
  EXPECT_TRUE(has(errors_of(solid_job(csg, R"([{"type": "isosurface"}, {"type": "isosurface"}])")), "/stages/1",
                  "first stage"));
  // A mesh input has nothing to extract from: wrap is the stage for meshes.
  EXPECT_TRUE(has(errors_of(minimal(R"([{"type": "isosurface"}])")), "/stages/0", "wrap"));
  EXPECT_TRUE(has(errors_of(solid_job(R"({"path": "a.stl", "csg": {"sphere": {"center": [0,0,0], "radius": 1}}})",
                                      R"([{"type": "isosurface"}])")),
                  "/input", "only one"));
}

TEST(JobSpec, VolumeInputIsReadAndChecked) {
  const JobSpec spec = parse_job(
      solid_job(R"({"volume": {"path": "ct/tooth.raw", "dims": [103, 94, 161], "type": "uint8",
                               "spacing": [1, 1, 1], "iso": 100, "inside": "above"}})",
                R"([{"type": "isosurface"}])"),
      kJob);
  ASSERT_TRUE(spec.volume);
  EXPECT_EQ(spec.volume->path, fs::path("/jobs/car/ct/tooth.raw"));
  EXPECT_EQ(spec.volume->format, "raw");
  EXPECT_EQ(spec.volume->dims[2], 161);
  EXPECT_EQ(spec.volume->iso, 100);
  const Diagnostics d = errors_of(solid_job(
      R"({"volume": {"path": "v.raw", "dims": [10, 1.5, 4], "type": "uint9", "inside": "abov"}})",
      R"([{"type": "isosurface"}])"));
  EXPECT_TRUE(has(d, "/input/volume/dims/1", "integer")) << d.summary();
  EXPECT_TRUE(has(d, "/input/volume/type", "uint8")) << d.summary();
  EXPECT_TRUE(has(d, "/input/volume/inside", "above")) << d.summary();
  EXPECT_TRUE(has(d, "/input/volume", "missing required key 'iso'")) << d.summary();
}

TEST(JobSpec, RemeshAndWrapParamsAreRead) {
  const JobSpec spec = parse_job(minimal(R"([{"type": "wrap", "resolution": 256, "keep_regions": false},
                                             {"type": "remesh", "target_edge_length_rel": 0.005, "adaptive": true,
                                              "iterations": 5}])"),
                                 kJob);
  const auto& w = std::get<meshprep::WrapParams>(spec.stages[0].params);
  EXPECT_EQ(w.resolution, 256);
  EXPECT_FALSE(w.keep_regions);
  const auto& r = std::get<meshprep::RemeshParams>(spec.stages[1].params);
  EXPECT_EQ(r.target_edge_length_rel, 0.005);
  EXPECT_TRUE(r.adaptive);
  EXPECT_EQ(r.iterations, 5);
  EXPECT_TRUE(has(errors_of(minimal(R"([{"type": "remesh", "iteratons": 3}])")), "/stages/0/iteratons", "iterations"));
}

// resample_blends' "fishbones": points and radius read, its own profile; every malformed entry
// named by its pointer (not an object, a short spine, a bad point, a missing or non-positive
// radius, an unknown key with a did-you-mean, a profile that does not exist).
TEST(JobSpec, ListedFishbonesAreReadAndChecked) {
  const JobSpec spec = parse_job(minimal(R"([{"type": "resample_blends", "profile": "keep",
      "fishbones": [{"spine": [[0, 0, 0], [1, 0, 0], [2, 0.5, 0]], "radius": 0.25, "profile": "sharp"},
                    {"spine": [[0, 0, 1], [0, 1, 1]], "radius": 2}]}])"),
                                 kJob);
  const auto& p = std::get<meshprep::ResampleBlendsParams>(spec.stages[0].params);
  ASSERT_EQ(p.fishbones.size(), 2u);
  EXPECT_EQ(p.fishbones[0].spine.size(), 3u);
  EXPECT_EQ(p.fishbones[0].spine[2][1], 0.5);
  EXPECT_EQ(p.fishbones[0].radius, 0.25);
  EXPECT_EQ(p.fishbones[0].profile, "sharp");
  EXPECT_EQ(p.fishbones[1].profile, "");
  auto bad = [](const std::string& fishbones) {
    return errors_of(minimal(R"([{"type": "resample_blends", "fishbones": )" + fishbones + "}]"));
  };
  EXPECT_TRUE(has(bad("{}"), "/stages/0/fishbones", "array"));
  EXPECT_TRUE(has(bad("[3]"), "/stages/0/fishbones/0", "object"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0]], "radius": 1}])"), "/stages/0/fishbones/0/spine", "2 points"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1, 0]], "radius": 1}])"), "/stages/0/fishbones/0/spine/1", "[x, y, z]"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1, "a", 0]], "radius": 1}])"), "/stages/0/fishbones/0/spine/1/1", "number"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1, 0, 0]]}])"), "/stages/0/fishbones/0", "radius"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1, 0, 0]], "radius": 0}])"), "/stages/0/fishbones/0/radius", "> 0"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [0, 0, 0]], "radius": 1}])"), "/stages/0/fishbones/0/spine/1", "repeats"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1, 0, 0]], "radius": 1, "radiuss": 2}])"), "/stages/0/fishbones/0/radiuss",
                  "radius"));
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1, 0, 0]], "radius": 1, "profile": "round"}])"), "/stages/0/fishbones/0/profile",
                  "sharp"));
  // Bounded work: a spine of a million radii, too many points, too many fishbones.
  EXPECT_TRUE(has(bad(R"([{"spine": [[0, 0, 0], [1e9, 0, 0]], "radius": 1}])"), "/stages/0/fishbones/0/radius", "millionth"));
  std::string many = "[";
  for (int i = 0; i <= 10000; ++i) many += std::string(i ? "," : "") + "[" + std::to_string(i) + ", 0, 0]";
  EXPECT_TRUE(has(bad(R"([{"spine": )" + many + R"(], "radius": 1}])"), "/stages/0/fishbones/0/spine", "more than"));
  std::string list = "[";
  for (int i = 0; i <= 1000; ++i) list += std::string(i ? "," : "") + R"({"spine": [[0, 0, 0], [1, 0, 0]], "radius": 1})";
  EXPECT_TRUE(has(bad(list + "]"), "/stages/0/fishbones", "more than"));
}

// The issue's spelling of a new fillet radius: "profile": {"radius": r}, on the stage and on a
// fishbone; other objects and a radius given twice are refused at /profile.
TEST(JobSpec, ProfileRadiusObjectIsRead) {
  const JobSpec spec = parse_job(minimal(R"([{"type": "resample_blends", "profile": {"radius": 0.5},
      "fishbones": [{"spine": [[0, 0, 0], [1, 0, 0]], "radius": 1, "profile": {"radius": 0.25}}]}])"),
                                 kJob);
  const auto& p = std::get<meshprep::ResampleBlendsParams>(spec.stages[0].params);
  EXPECT_EQ(p.profile, "radius");
  EXPECT_EQ(p.profile_radius, 0.5);
  ASSERT_EQ(p.fishbones.size(), 1u);
  EXPECT_EQ(p.fishbones[0].profile, "radius");
  EXPECT_EQ(p.fishbones[0].profile_radius, 0.25);
  EXPECT_TRUE(has(errors_of(minimal(R"([{"type": "resample_blends", "profile": {"r": 1}}])")), "/stages/0/profile", "radius"));
  EXPECT_TRUE(has(errors_of(minimal(R"([{"type": "resample_blends", "profile": {"radius": 1}, "profile_radius": 2}])")),
                  "/stages/0/profile", "twice"));
  EXPECT_TRUE(has(errors_of(minimal(R"([{"type": "resample_blends", "profile": {"radius": -1}}])")), "/stages/0/profile_radius", ">= 0"));
}
