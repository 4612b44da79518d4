// The job's outputs beside the mesh: the ParaView files (output.vtp with the report's per-face
// values, feature lines as .vtp polylines), read back with VTK's own reader (Debian's
// python3-vtk9; skipped when absent) and checked against the JSON report of the same run; the
// writer's own refusals; the HTML report's 3D view (its display copy, and the page drawn in
// headless Chromium); and the output keys a job may leave out (the report defaults next to the
// mesh; a job that only measures writes no mesh).
#include "io/vtp.h"
#include "pipeline/core/error.h"
#include "report/report_view.h"
#include "tests/support/jobs.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using meshprep::test::JobRun;
using meshprep::test::run_command;
using meshprep::test::TempDir;
using meshprep::test::write_text;
using nlohmann::json;

namespace {

const fs::path kShared = MESHPREP_SHARED_MESHES;
const fs::path kRepo = fs::path(MESHPREP_TEST_DATA).parent_path().parent_path();
const fs::path kReader = kRepo / "tests/support/read_vtp.py";

bool have_vtk() { return run_command("/usr/bin/python3 -c 'import vtk' 2>/dev/null").exit_code == 0; }

// One JSON object per file (tests/support/read_vtp.py).
std::vector<json> read_vtp(const std::vector<fs::path>& files) {
  std::string cmd = "/usr/bin/python3 '" + kReader.string() + "'";
  for (const auto& f : files) cmd += " '" + f.string() + "'";
  const auto r = run_command(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<json> out;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

// An ASCII STL of `soup`, its faces named by `name_of(normal)` (solid per name, in first-seen order).
std::string named_stl(const meshprep::TriangleSoup& soup, const std::function<std::string(const meshprep::Vec3&)>& name_of) {
  std::vector<std::string> order;
  std::map<std::string, std::string> body;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    meshprep::Vec3 p[3];
    for (int k = 0; k < 3; ++k) {
      const auto v = soup.vertex(soup.triangles[3 * t + k]);
      p[k] = meshprep::Vec3(v[0], v[1], v[2]);
    }
    meshprep::Vec3 n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
    n.normalize();
    const std::string name = name_of(n);
    if (!body.count(name)) order.push_back(name);
    std::ostringstream f;
    f.precision(17);
    f << "facet normal " << n[0] << ' ' << n[1] << ' ' << n[2] << "\n outer loop\n";
    for (const auto& q : p) f << "  vertex " << q[0] << ' ' << q[1] << ' ' << q[2] << "\n";
    f << " endloop\nendfacet\n";
    body[name] += f.str();
  }
  std::string out;
  for (const auto& name : order) out += "solid " + name + "\n" + body[name] + "endsolid " + name + "\n";
  return out;
}

struct Case {
  std::string name;
  fs::path input;
  json stages;
};

// Every array a viewer needs is there, with the counts and extremes the report gives for the same mesh.
void expect_vtp_matches_report(const Case& c, const fs::path& dir) {
  SCOPED_TRACE(c.name);
  json job = {{"input", {{"path", c.input.string()}}}, {"stages", c.stages}};
  const bool with_lines = c.stages.dump().find("\"features\"") != std::string::npos;
  job["output"] = {{"vtp", c.name + ".vtp"}};
  if (with_lines) job["output"]["features"] = c.name + "_lines.vtp";
  const JobRun run = meshprep::test::run_job_in(MESHPREP_BINARY, dir, c.name, job);
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.err << run.summary.dump();
  const json& rep = run.report;
  std::vector<fs::path> files = {dir / (c.name + ".vtp")};
  if (with_lines) files.push_back(dir / (c.name + "_lines.vtp"));
  const std::vector<json> got = read_vtp(files);
  ASSERT_EQ(got.size(), files.size());
  const json& m = got[0];
  EXPECT_EQ(m["errors"], 0);
  EXPECT_EQ(m["polys"], rep["topology"]["faces"]);
  EXPECT_EQ(m["points"], rep["topology"]["vertices"]);
  const json& cd = m["cell_data"];
  for (const char* a : {"region", "normal_deviation_deg", "min_angle_deg", "triangle_quality", "self_intersecting"}) {
    ASSERT_TRUE(cd.contains(a)) << a << " missing: " << cd.dump();
    EXPECT_EQ(cd[a]["tuples"], rep["topology"]["faces"]) << a;
  }
  // Float32 per face against the report's doubles.
  EXPECT_NEAR(cd["normal_deviation_deg"]["range"][1].get<double>(), rep["normal_deviation"]["max_deg"].get<double>(), 1e-4);
  EXPECT_NEAR(cd["min_angle_deg"]["range"][0].get<double>(), rep["triangle_quality"]["min_angle_deg"].get<double>(), 1e-4);
  EXPECT_NEAR(cd["triangle_quality"]["range"][0].get<double>(), rep["triangle_quality"]["min_quality"].get<double>(), 1e-5);
  // Regions: the report's names, by id; every face's id is one of them.
  std::vector<std::string> names;
  for (const auto& r : rep["regions"]) names.push_back(r["name"]);
  EXPECT_EQ(m["field_data"]["region_names"]["values"].get<std::vector<std::string>>(), names);
  EXPECT_GE(cd["region"]["range"][0].get<double>(), 0);
  EXPECT_LE(cd["region"]["range"][1].get<double>(), static_cast<double>(names.size()) - 1);
  // Self-intersections: the faces of the report's pairs (all of them are listed when few).
  const auto pairs = rep["topology"]["self_intersecting_pairs"].get<std::size_t>();
  const auto& examples = rep["topology"]["self_intersection_examples"];
  if (pairs > 0 && examples.size() == pairs) {
    std::set<std::size_t> faces;
    for (const auto& e : examples) faces.insert({e[0].get<std::size_t>(), e[1].get<std::size_t>()});
    EXPECT_EQ(cd["self_intersecting"]["sum"].get<double>(), static_cast<double>(faces.size()));
  } else {
    EXPECT_EQ(cd["self_intersecting"]["sum"].get<double>() > 0, pairs > 0);
  }
  if (!with_lines) return;
  // Feature lines: the remesh's feature edges, each on two faces of the closed output.
  std::size_t feature_edges = 0;
  for (const auto& s : rep["stages"])
    if (s["type"] == "remesh") feature_edges = s["details"]["feature_edges_out"];
  const json& lines = got[1];
  EXPECT_EQ(lines["errors"], 0);
  EXPECT_EQ(lines["line_segments"].get<std::size_t>(), feature_edges);
  EXPECT_EQ(lines["cell_data"]["line_id"]["tuples"], lines["lines"]);
  EXPECT_EQ(cd["feature_edges"]["sum"].get<double>(), 2.0 * static_cast<double>(feature_edges));
  EXPECT_EQ(m["point_data"]["vertex_class"]["tuples"], rep["topology"]["vertices"]);
}

}  // namespace

TEST(VtkOutput, ParaViewReadsEveryArrayAsTheReportCountsIt) {
  if (!have_vtk()) GTEST_SKIP() << "python3-vtk9 not installed (/usr/bin/python3 -c 'import vtk')";
  TempDir dir("vtp_out");
  // Named patches (an ASCII STL with two solids), two boxes that cross, a filleted part through the
  // mission's chain, and real parts with feature lines when ../shared is there.
  write_text(dir / "lidded.stl", named_stl(meshprep::test::box({0, 0, 0}, {2, 1, 1}, 4), [](const meshprep::Vec3& n) {
               return n[2] > 0.5 ? std::string("lid") : std::string("walls");
             }));
  meshprep::TriangleSoup crossing = meshprep::test::concat(meshprep::test::box({0, 0, 0}, {1, 1, 1}, 2),
                                                           meshprep::test::box({0.5, 0.3, 0.2}, {1.5, 1.3, 1.2}, 2));
  write_text(dir / "crossing.stl", named_stl(crossing, [](const meshprep::Vec3&) { return std::string("body"); }));
  const json chain = json::array({{{"type", "clean"}}, {{"type", "features"}}, {{"type", "resample_blends"}, {"size", 1.0}},
                                  {{"type", "remesh"}, {"target_edge_length", 1.0}}});
  std::vector<Case> cases = {
      {"lidded", dir / "lidded.stl",
       json::array({{{"type", "features"}}, {{"type", "remesh"}, {"target_edge_length_rel", 0.05}}})},
      {"crossing", dir / "crossing.stl", json::array({{{"type", "clean"}}})},
      {"filleted", kRepo / "examples/filleted_block.stl", chain},
  };
  for (const char* part : {"fandisk.off", "abc3.stl"})
    if (fs::exists(kShared / part))
      cases.push_back({fs::path(part).stem().string(), kShared / part,
                       json::array({{{"type", "clean"}}, {{"type", "features"}}, {{"type", "remesh"}}})});
  for (const Case& c : cases) expect_vtp_matches_report(c, dir.path());

  // Curvature where the mesh still carries it (features alone): a sphere of radius 2 has both
  // principal curvatures 1/2, convex.
  write_text(dir / "ball.stl", named_stl(meshprep::test::sphere({0, 0, 0}, 2, 4), [](const meshprep::Vec3&) { return std::string("ball"); }));
  const JobRun run = meshprep::test::run_job_in(MESHPREP_BINARY, dir.path(), "ball",
                                                {{"input", {{"path", "ball.stl"}}}, {"stages", json::array({{{"type", "features"}}})},
                                                 {"output", {{"vtp", "ball.vtp"}}}});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json ball = read_vtp({dir / "ball.vtp"}).at(0);
  for (const char* k : {"kmin", "kmax"}) {
    ASSERT_TRUE(ball["point_data"].contains(k)) << ball["point_data"].dump();
    EXPECT_GT(ball["point_data"][k]["range"][0].get<double>(), 0.45) << k;
    EXPECT_LT(ball["point_data"][k]["range"][1].get<double>(), 0.55) << k;
  }
}

TEST(VtkOutput, WriterRefusesArraysThatDoNotFitTheCells) {
  meshprep::io::VtpPolyData d;
  d.points = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  d.triangles = {0, 1, 2};
  d.cell_data.push_back({"ok", 1, std::vector<float>{1.f}});
  EXPECT_NO_THROW(meshprep::io::vtp_bytes(d));
  d.cell_data.push_back({"short", 1, std::vector<float>{}});
  EXPECT_THROW(meshprep::io::vtp_bytes(d), meshprep::Error);
  d.cell_data.pop_back();
  d.cell_data.push_back({"a\"b", 1, std::vector<float>{1.f}});
  EXPECT_THROW(meshprep::io::vtp_bytes(d), meshprep::Error);
  d.cell_data.pop_back();
  d.triangles = {0, 1, 3};
  EXPECT_THROW(meshprep::io::vtp_bytes(d), meshprep::Error);
  d.triangles = {0, 1, 2};
  d.field_data.push_back({"names", {std::string("a\0b", 3)}});
  EXPECT_THROW(meshprep::io::vtp_bytes(d), meshprep::Error);
}

// The byte layout VTK reads: each array's offset points at its UInt64 byte count in the block after '_'.
TEST(VtkOutput, AppendedOffsetsPointAtEachArraysByteCount) {
  meshprep::io::VtpPolyData d;
  d.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  d.triangles = {0, 1, 2, 1, 3, 2};
  d.cell_data.push_back({"q", 1, std::vector<std::uint8_t>{7, 9}});
  d.point_data.push_back({"k", 1, std::vector<double>{0.5, 1.5, 2.5, 3.5}});
  const std::string bytes = meshprep::io::vtp_bytes(d);
  const std::size_t start = bytes.find("encoding=\"raw\">\n_") + std::strlen("encoding=\"raw\">\n_");
  ASSERT_NE(start, std::string::npos);
  auto count_at = [&](const std::string& name) {
    const std::size_t at = bytes.find("Name=\"" + name + "\"");
    const std::size_t o = bytes.find("offset=\"", at) + 8;
    const std::size_t offset = std::stoull(bytes.substr(o));
    std::uint64_t n = 0;
    std::memcpy(&n, bytes.data() + start + offset, 8);
    return std::make_pair(n, start + offset + 8);
  };
  EXPECT_EQ(count_at("q").first, 2u);
  EXPECT_EQ(count_at("k").first, 32u);
  EXPECT_EQ(count_at("Points").first, 96u);
  const auto [n, data] = count_at("offsets");
  EXPECT_EQ(n, 8u);  // two Int32 offsets
  std::int32_t second = 0;
  std::memcpy(&second, bytes.data() + data + 4, 4);
  EXPECT_EQ(second, 6);
  double k2 = 0;
  std::memcpy(&k2, bytes.data() + count_at("k").second + 16, 8);
  EXPECT_EQ(k2, 2.5);
}

// A report left out goes next to the mesh; a job that only measures writes just its report; a job
// with neither is refused with its pointer.
TEST(OutputSpec, ReportDefaultsNextToTheMeshAndAJobMayOnlyMeasure) {
  TempDir dir("outputs_spec");
  write_text(dir / "box.stl", named_stl(meshprep::test::box({0, 0, 0}, {1, 1, 1}, 2), [](const meshprep::Vec3&) { return std::string("b"); }));
  auto run = [&](const std::string& name, const json& output) {
    const json job = {{"version", 1}, {"name", name}, {"input", {{"path", "box.stl"}}}, {"stages", json::array({{{"type", "clean"}}})},
                      {"output", output}};
    write_text(dir / (name + ".json"), job.dump());
    return run_command("cd '" + dir.path().string() + "' && '" + std::string(MESHPREP_BINARY) + "' run " + name + ".json");
  };
  auto r = run("meshonly", {{"mesh", "out/cleaned.stl.gz"}});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/cleaned.stl.gz"));
  ASSERT_TRUE(fs::exists(dir / "out/cleaned.report.json"));
  EXPECT_EQ(json::parse(meshprep::test::read_text(dir / "out/cleaned.report.json"))["status"], "succeeded");

  r = run("measure", {{"report", "measured.json"}});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "measured.json"));
  EXPECT_EQ(json::parse(meshprep::test::read_text(dir / "measured.json"))["topology"]["closed"], true);
  EXPECT_EQ(json::parse(r.out)["outputs"].size(), 1u);  // no mesh written

  r = run("neither", {{"html", "x.html"}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("/output"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("needs 'mesh' or 'report'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "x.html"));

  // Two outputs on one file are refused also when there is no mesh.
  r = run("clash", {{"report", "same.json"}, {"html", "same.json"}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("/output/html"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is the same file as /output/report"), std::string::npos) << r.out;

  r = run("badvtp", {{"mesh", "m.stl"}, {"vtp", "m.vtk"}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("/output/vtp"), std::string::npos) << r.out;
}

// A big mesh is shown through a clustered copy under the cap, whose faces keep the worst values of
// the faces merged into them; the listed worst faces are the mesh's own, in order.
TEST(ReportView, BigMeshesAreShownThroughAClusteredCopyThatKeepsTheWorstValues) {
  for (int nu : {96, 160, 256}) {
    SCOPED_TRACE(nu);
    const meshprep::Mesh mesh = meshprep::test::to_mesh(meshprep::test::torus(3, 1, nu, nu / 2));
    const std::size_t nf = mesh.n_faces();
    meshprep::QualityFaceFields fields;
    for (std::size_t f = 0; f < nf; ++f) {
      fields.normal_deviation_deg.push_back(static_cast<float>((f * 7919) % 1000) / 100.f);
      fields.min_angle_deg.push_back(20.f + static_cast<float>((f * 104729) % 4000) / 100.f);
    }
    const float dev_max = *std::max_element(fields.normal_deviation_deg.begin(), fields.normal_deviation_deg.end());
    const float angle_min = *std::min_element(fields.min_angle_deg.begin(), fields.min_angle_deg.end());
    for (std::size_t cap : {std::size_t{2000}, nf / 3, nf}) {
      const meshprep::report::ReportView v = meshprep::report::make_report_view(mesh, fields, cap);
      const std::size_t shown = v.triangles.size() / 3;
      EXPECT_LE(shown, cap);
      EXPECT_GT(shown, cap / 4) << "the copy is far coarser than it needs to be";
      EXPECT_EQ(v.cell > 0, cap < nf);
      ASSERT_EQ(v.normal_deviation_deg.size(), shown);
      ASSERT_EQ(v.min_angle_deg.size(), shown);
      ASSERT_EQ(v.region.size(), shown);
      for (std::uint32_t i : v.triangles) ASSERT_LT(i, v.positions.size() / 3);
      EXPECT_LE(*std::max_element(v.normal_deviation_deg.begin(), v.normal_deviation_deg.end()), dev_max);
      EXPECT_GE(*std::min_element(v.min_angle_deg.begin(), v.min_angle_deg.end()), angle_min);
      ASSERT_EQ(v.worst_deviation.size(), meshprep::report::kWorstFaces);
      EXPECT_EQ(v.worst_deviation.front().value, dev_max);
      EXPECT_EQ(v.worst_angle.front().value, angle_min);
      for (std::size_t k = 1; k < v.worst_deviation.size(); ++k) EXPECT_GE(v.worst_deviation[k - 1].value, v.worst_deviation[k].value);
    }
  }
}

// The HTML report of a job draws its mesh in headless Chromium (WebGL by SwiftShader), with no
// console error, and the page stays one file.
TEST(ReportView, HtmlReportDrawsTheMeshInHeadlessChromium) {
  const fs::path chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "chromium not installed";
  std::string three, orbit, why;
  if (!meshprep::report::load_three_js(three, orbit, why)) GTEST_SKIP() << why;
  TempDir dir("report_view");
  json job = {{"input", {{"path", (kRepo / "examples/filleted_block.stl").string()}}},
              {"stages", json::array({{{"type", "clean"}}, {{"type", "features"}}, {{"type", "remesh"}, {"target_edge_length", 2.0}}})}};
  job["output"] = {{"html", "view.html"}};
  const JobRun run = meshprep::test::run_job_in(MESHPREP_BINARY, dir.path(), "view", job);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string page = meshprep::test::read_text(dir / "view.html");
  EXPECT_EQ(page.find("src=\"http"), std::string::npos) << "the page must not load anything";
  EXPECT_NE(page.find("id=\"view-canvas\""), std::string::npos);
  TempDir profile("chromium_profile");
  const auto r = run_command("timeout 120 " + chromium.string() +
                             " --headless --no-sandbox --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader"
                             " --disable-background-networking --disable-component-update --disable-sync --no-first-run"
                             " --enable-logging=stderr --v=0 --window-size=1200,1600 --user-data-dir=" +
                             profile.path().string() + " --dump-dom 'file://" + (dir / "view.html").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("data-ready=\"1\""), std::string::npos) << "the view's script did not run to its end";
  const std::size_t at = r.out.find("data-drawn=\"");
  ASSERT_NE(at, std::string::npos) << r.out.substr(0, 2000);
  const long drawn = std::stol(r.out.substr(at + 12));
  EXPECT_GT(drawn, 960L * 600L / 20) << "the canvas is almost all background";
  EXPECT_LT(drawn, 960L * 600L) << "the canvas has no background left (nothing framed)";
  EXPECT_EQ(r.err.find("Uncaught"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(":CONSOLE("), std::string::npos) << r.err;
}
