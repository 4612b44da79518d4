// The CLI contract, end to end through the real binary: exit codes, JSON on stdout, outputs
// written atomically and only inside the output root, no partial output on any failure.
#include "io/mesh_io.h"
#include "service/malloc_setup.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

namespace fs = std::filesystem;
using meshprep::test::run_command;
using meshprep::test::TempDir;
using meshprep::test::write_text;
using nlohmann::json;

namespace {

const std::string kBin = MESHPREP_BINARY;

meshprep::test::CommandResult meshprep_cmd(const std::string& args) { return run_command(kBin + " " + args); }

std::string job_text(const std::string& input, const std::string& stages = R"([{"type": "clean"}])",
                     const std::string& gates = "{}", const std::string& mesh_out = "out/result.stl") {
  return R"({"version": 1, "name": "t", "input": {"path": ")" + input + R"("}, "stages": )" + stages +
         R"(, "output": {"mesh": ")" + mesh_out +
         R"(", "report": "out/report.json", "html": "out/report.html"}, "gates": )" + gates + "}";
}

// Every file below dir (to check that failures leave nothing behind, not even temp files).
std::vector<fs::path> files_below(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
  return out;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    // STL-style input: the box soup written as binary STL (unwelded on disk).
    meshprep::io::write_mesh(meshprep::test::box({0, 0, 0}, {2, 1, 1}, 3), dir_ / "box.stl");
  }
  TempDir dir_{"cli"};
};

}  // namespace

TEST(CliBasics, VersionHelpAndUsageErrors) {
  auto r = meshprep_cmd("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("meshprep"), std::string::npos);
  r = meshprep_cmd("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("run"), std::string::npos);
  EXPECT_EQ(meshprep_cmd("run --help").exit_code, 0);
  EXPECT_EQ(meshprep_cmd("").exit_code, 2);
  EXPECT_EQ(meshprep_cmd("frobnicate").exit_code, 2);
  EXPECT_EQ(meshprep_cmd("run").exit_code, 2);
  EXPECT_EQ(meshprep_cmd("report --bogus x.stl").exit_code, 2);
}

TEST_F(Cli, RunWritesMeshReportAndHtml) {
  write_text(dir_ / "job.json", job_text("box.stl", R"([{"type": "clean"}])", R"({"closed": true, "manifold": true})"));
  const auto r = meshprep_cmd("run " + (dir_ / "job.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["status"], "succeeded");
  EXPECT_EQ(summary["outputs"].size(), 3u);
  const json report = json::parse(meshprep::test::read_text(dir_ / "out/report.json"));
  EXPECT_EQ(report["schema"], "meshprep.report/1");
  EXPECT_EQ(report["input"]["triangles"], 6 * 9 * 2);
  EXPECT_EQ(report["stages"][0]["type"], "clean");
  EXPECT_EQ(report["topology"]["closed"], true);
  EXPECT_EQ(report["topology"]["faces"], 108);
  EXPECT_EQ(report["topology"]["vertices"], 56);  // 8 corners + 12 edges x 2 + 6 faces x 4
  EXPECT_EQ(report["job"]["hash"].get<std::string>().size(), 64u);
  EXPECT_NEAR(report["normal_deviation"]["max_deg"].get<double>(), 0, 1e-9);
  EXPECT_NEAR(report["distance"]["hausdorff"].get<double>(), 0, 1e-9);
  EXPECT_EQ(report["gates"].size(), 2u);
  const std::string html = meshprep::test::read_text(dir_ / "out/report.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  // The written mesh reads back as the same closed box.
  const auto soup = meshprep::io::read_mesh(dir_ / "out/result.stl");
  EXPECT_EQ(soup.triangle_count(), 108u);
  // Same input and spec give the same hash and the same mesh bytes.
  const std::string first = meshprep::test::read_text(dir_ / "out/result.stl");
  ASSERT_EQ(meshprep_cmd("run " + (dir_ / "job.json").string()).exit_code, 0);
  EXPECT_EQ(first, meshprep::test::read_text(dir_ / "out/result.stl"));
  const json again = json::parse(meshprep::test::read_text(dir_ / "out/report.json"));
  EXPECT_EQ(report["job"]["hash"], again["job"]["hash"]);
}

TEST_F(Cli, FeaturesAndDecimateStagesWriteFeatureLinesAndDetails) {
  write_text(dir_ / "job.json", R"({"version": 1, "input": "box.stl",
      "stages": [{"type": "clean"}, {"type": "features", "angle_deg": 40}, {"type": "decimate", "target_faces": 12}],
      "output": {"mesh": "out/m.ply", "report": "out/r.json", "features": "out/lines.eMesh"},
      "gates": {"closed": true, "max_hausdorff_rel": 1e-9, "max_normal_deviation_deg": 1e-6}})");
  const auto r = meshprep_cmd("run " + (dir_ / "job.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json report = json::parse(meshprep::test::read_text(dir_ / "out/r.json"));
  const json& features = report["stages"][1]["details"];
  EXPECT_EQ(features["lines"], 12);
  EXPECT_EQ(features["corners"], 8);
  EXPECT_EQ(features["feature_edges"], 12 * 3);
  const json& decimate = report["stages"][2]["details"];
  EXPECT_EQ(decimate["faces_out"], 12);
  EXPECT_EQ(report["topology"]["faces"], 12);
  EXPECT_EQ(report["normal_jump"]["features_from_property"], true);
  const std::string emesh = meshprep::test::read_text(dir_ / "out/lines.eMesh");
  EXPECT_NE(emesh.find("featureEdgeMesh"), std::string::npos);
  // A feature-line output needs a features stage.
  write_text(dir_ / "bad.json", R"({"version": 1, "input": "box.stl", "stages": [],
      "output": {"mesh": "m.stl", "report": "r.json", "features": "l.eMesh"}})");
  const auto bad = meshprep_cmd("validate " + (dir_ / "bad.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("/output/features"), std::string::npos) << bad.out;
}

TEST_F(Cli, EmptyStageListIsAllowed) {
  write_text(dir_ / "job.json", job_text("box.stl", "[]", "{}", "out/m.obj"));
  const auto r = meshprep_cmd("run " + (dir_ / "job.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/m.obj"));
}

TEST_F(Cli, FailedGatesExitOneWithOutputsWritten) {
  write_text(dir_ / "job.json", job_text("box.stl", R"([{"type": "clean"}])", R"({"min_angle_deg": 50, "closed": true})"));
  const auto r = meshprep_cmd("run " + (dir_ / "job.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["status"], "gates_failed");
  ASSERT_EQ(summary["gates_failed"].size(), 1u);
  EXPECT_EQ(summary["gates_failed"][0]["name"], "min_angle_deg");
  // 2/3 x 1/3 grid cells (binary STL stores floats) on the long faces: the smallest angle is atan(1/2).
  EXPECT_NEAR(summary["gates_failed"][0]["value"].get<double>(), std::atan(0.5) * 180 / M_PI, 1e-4);  // float STL
  EXPECT_TRUE(fs::exists(dir_ / "out/result.stl"));
  EXPECT_TRUE(fs::exists(dir_ / "out/report.json"));
}

TEST_F(Cli, InvalidJobExitsTwoWithPointers) {
  write_text(dir_ / "job.json", job_text("box.stl", R"([{"type": "clean", "weld_tolerance": -3}])"));
  auto r = meshprep_cmd("validate " + (dir_ / "job.json").string());
  EXPECT_EQ(r.exit_code, 2);
  json v = json::parse(r.out);
  EXPECT_EQ(v["valid"], false);
  EXPECT_EQ(v["errors"][0]["pointer"], "/stages/0/weld_tolerance");
  EXPECT_NE(r.err.find("/stages/0/weld_tolerance"), std::string::npos);
  r = meshprep_cmd("run " + (dir_ / "job.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // A good job validates.
  write_text(dir_ / "good.json", job_text("box.stl"));
  r = meshprep_cmd("validate " + (dir_ / "good.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["valid"], true);
  // A missing job file is a usage error.
  EXPECT_EQ(meshprep_cmd("validate " + (dir_ / "nope.json").string()).exit_code, 2);
  EXPECT_EQ(meshprep_cmd("run " + (dir_ / "nope.json").string()).exit_code, 2);
}

// Bytes that are not UTF-8 never abort (issue 21; it was exit 4 with an empty `where` for a
// Latin-1 solid name, and exit 134 for a job spec holding one): a Latin-1 name is read as
// Latin-1 and the job succeeds; a spec that is not UTF-8 is an invalid job (exit 2) whose message
// shows the byte escaped; a file name that is not UTF-8 is escaped in the error.
TEST_F(Cli, NamesAndSpecsThatAreNotUtf8) {
  const std::string facet =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n"
      "facet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  write_text(dir_ / "latin.stl", "solid Geh\xe4use\n" + facet + "endsolid Geh\xe4use\n");
  write_text(dir_ / "latin.json", job_text("latin.stl"));
  auto r = meshprep_cmd("run " + (dir_ / "latin.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json report = json::parse(meshprep::test::read_text(dir_ / "out/report.json"));
  EXPECT_EQ(report["input"]["region_names"], json::array({"Geh\xc3\xa4use"}));
  EXPECT_EQ(report["input"]["region_names_from_latin1"], 1);

  std::string spec = job_text("latin.stl");
  spec.replace(spec.find("\"t\""), 3, "\"Geh\xe4use\"");
  write_text(dir_ / "badname.json", spec);
  r = meshprep_cmd("run " + (dir_ / "badname.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const json out = json::parse(r.out);
  EXPECT_NE(out["errors"][0]["message"].get<std::string>().find("\\xE4"), std::string::npos) << out.dump();

  r = meshprep_cmd("report '" + (dir_ / "Geh\xe4use.stl").string() + "'");  // a job cannot name it: JSON is UTF-8
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(json::parse(r.out)["error"]["where"].get<std::string>().find("Geh\\xE4use.stl"), std::string::npos) << r.out;
}

// Outputs that could not be written are refused by validate (and run) before any work (issue 21:
// they passed validate and the run ended with exit 4): a path that is a folder, a path through a
// file, a path through a symlink to nothing.
// A gzip bomb stops early (issue 21: 8 MB of gzipped zeros cost 8.4 GB and 65 s before exit 5):
// reading stops past 100 times the file's size (meshes compress 3-15 times) with exit 5, and the
// reader's peak memory stays near that bound, measured with getrusage in the child.
TEST_F(Cli, GzipBombStopsAtTheRatioCap) {
  const fs::path bomb = dir_ / "bomb.stl.gz";
  ASSERT_EQ(run_command("(head -c 268435456 /dev/zero | gzip -1 > '" + bomb.string() + "')").exit_code, 0);
  const auto r = meshprep_cmd("report '" + bomb.string() + "'");
  EXPECT_EQ(r.exit_code, 5) << r.out;
  EXPECT_NE(r.out.find("times its"), std::string::npos) << r.out;
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024;  // kB on Linux
  const double bound_mb = 100.0 * static_cast<double>(fs::file_size(bomb)) / (1 << 20) + 160;  // the cap + the binary's own
  std::printf("gzip bomb of %.2f MB (256 MiB of zeros): peak RSS %.0f MB, bound %.0f MB\n",
              static_cast<double>(fs::file_size(bomb)) / (1 << 20), peak_mb, bound_mb);
  EXPECT_LT(peak_mb, bound_mb);
}

// A 1 GiB (sparse) file of zeros is refused from its first bytes (issue 21: a 2 GB one was read
// whole first, 3.6 GB): as STL (its count does not match its size), OBJ and OFF (NUL bytes in text), and as
// .gz (no gzip magic), each with exit 3 and a peak RSS far under the file's size.
TEST_F(Cli, HugeFilesOfZerosAreRefusedFromTheirFirstBytes) {
  for (const char* name : {"zeros.stl", "zeros.obj", "zeros.off", "zeros.stl.gz"}) {
    const fs::path p = dir_ / name;
    { std::ofstream(p.string(), std::ios::binary).put('\0'); }
    fs::resize_file(p, std::uintmax_t{1} << 30);  // sparse where the file system allows
    const auto r = meshprep_cmd("report '" + p.string() + "'");
    EXPECT_EQ(r.exit_code, 3) << name << r.out;
    fs::remove(p);
  }
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  std::printf("1 GiB files of zeros: peak RSS %.0f MB\n", static_cast<double>(usage.ru_maxrss) / 1024);
  EXPECT_LT(static_cast<double>(usage.ru_maxrss) / 1024, 200.0);
}

// Two runs of the same report give the same numbers to the last bit (issue 21: sums in parallel
// came out in a different order, e.g. mean_min_angle_deg 43.46029050569397 vs ...976, so a gate
// at its limit could flip): the reports are equal once the timings are left out, on meshes past
// the parallel threshold.
TEST_F(Cli, ReportsAreBitIdenticalBetweenRuns) {
  auto without_times = [](json j) {
    std::function<void(json&)> strip = [&](json& v) {
      if (v.is_object()) {
        for (auto it = v.begin(); it != v.end();) {
          if (it.key().rfind("time", 0) == 0) it = v.erase(it);
          else strip(*it), ++it;
        }
      } else if (v.is_array()) {
        for (auto& e : v) strip(e);
      }
    };
    strip(j);
    return j;
  };
  for (const int level : {5, 6}) {
    meshprep::io::write_mesh(meshprep::test::sphere({0.1, -0.2, 0.3}, 1.7, level), dir_ / "s.stl");
    std::string first;
    for (int run = 0; run < 3; ++run) {
      const auto r = meshprep_cmd("report " + (dir_ / "s.stl").string());
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const std::string text = without_times(json::parse(r.out)).dump();
      if (run == 0) first = text;
      else EXPECT_EQ(text, first) << "level " << level << " run " << run;
    }
  }
}

TEST_F(Cli, OutputsThatCannotBeWrittenAreInvalid) {
  fs::create_directories(dir_ / "folder");
  write_text(dir_ / "plain", "x");
  fs::create_symlink(dir_ / "nowhere", dir_ / "dangling");
  for (const auto& [mesh_out, pointer] : std::vector<std::pair<std::string, std::string>>{
           {"folder", "/output/mesh"}, {"plain/result.stl", "/output/mesh"}, {"dangling/result.stl", "/output/mesh"}}) {
    write_text(dir_ / "job.json", job_text("box.stl", R"([{"type": "clean"}])", "{}", mesh_out));
    auto r = meshprep_cmd("validate " + (dir_ / "job.json").string());
    EXPECT_EQ(r.exit_code, 2) << mesh_out << r.out;
    const json v = json::parse(r.out);
    ASSERT_FALSE(v["errors"].empty()) << mesh_out;
    EXPECT_EQ(v["errors"][0]["pointer"], pointer) << mesh_out;
    r = meshprep_cmd("run " + (dir_ / "job.json").string());
    EXPECT_EQ(r.exit_code, 2) << mesh_out;
  }
  write_text(dir_ / "job.json", job_text("box.stl", R"([{"type": "clean"}])", "{}", "new/deeper/result.stl"));
  EXPECT_EQ(meshprep_cmd("validate " + (dir_ / "job.json").string()).exit_code, 0);  // folders still to be made are fine
}

TEST_F(Cli, OutputsOutsideTheRootAreRefusedAndNothingIsWritten) {
  for (const std::string bad : {"../escape.stl", "/tmp/meshprep_escape.stl"}) {
    write_text(dir_ / "job.json", job_text("box.stl", "[]", "{}", bad));
    const auto r = meshprep_cmd("run " + (dir_ / "job.json").string());
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.out.find("leaves the output root"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_.path().parent_path() / "escape.stl"));
  EXPECT_FALSE(fs::exists("/tmp/meshprep_escape.stl"));
  // --output-dir moves the root; the mesh then lands there.
  write_text(dir_ / "job.json", job_text("box.stl", "[]"));
  const auto r = meshprep_cmd("run --output-dir " + (dir_ / "elsewhere").string() + " " + (dir_ / "job.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "elsewhere/out/result.stl"));
}

TEST_F(Cli, BadInputExitsThreeAndLeavesNoOutput) {
  struct Case { std::string name, bytes; };
  const std::vector<Case> cases = {
      {"empty.stl", ""},
      {"garbage.stl", std::string(200, '\x07')},
      {"truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"},
      {"notgzip.stl.gz", "this is not gzip"},
  };
  for (const auto& c : cases) {
    TempDir d("cli_bad");
    write_text(d / c.name, c.bytes);
    write_text(d / "job.json", job_text(c.name));
    const auto r = meshprep_cmd("run " + (d / "job.json").string());
    EXPECT_EQ(r.exit_code, 3) << c.name << ": " << r.err;
    const json summary = json::parse(r.out);
    EXPECT_NE(summary["error"]["where"].get<std::string>().find(c.name), std::string::npos) << r.out;
    const auto files = files_below(d.path());
    EXPECT_EQ(files.size(), 2u) << c.name << ": something was left behind";
  }
  // A missing input file.
  write_text(dir_ / "job.json", job_text("missing.stl"));
  EXPECT_EQ(meshprep_cmd("run " + (dir_ / "job.json").string()).exit_code, 3);
}

TEST_F(Cli, HostileJobSpecsExitTwo) {
  write_text(dir_ / "deep.json", std::string(100000, '[') + std::string(100000, ']'));
  auto r = meshprep_cmd("run " + (dir_ / "deep.json").string());
  EXPECT_EQ(r.exit_code, 2);
  write_text(dir_ / "big.json", std::string(3 << 20, ' ') + "{}");
  r = meshprep_cmd("validate " + (dir_ / "big.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("limit"), std::string::npos);
}

TEST_F(Cli, ReportCommand) {
  auto r = meshprep_cmd("report " + (dir_ / "box.stl").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json report = json::parse(r.out);
  EXPECT_EQ(report["topology"]["closed"], true);
  EXPECT_TRUE(report["normal_deviation"].is_null() || !report.contains("normal_deviation"));
  r = meshprep_cmd("report " + (dir_ / "box.stl").string() + " --reference " + (dir_ / "box.stl").string() +
                   " --json " + (dir_ / "r.json").string() + " --html " + (dir_ / "r.html").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  report = json::parse(meshprep::test::read_text(dir_ / "r.json"));
  EXPECT_NEAR(report["normal_deviation"]["p95_deg"].get<double>(), 0, 1e-9);
  EXPECT_TRUE(fs::exists(dir_ / "r.html"));
  EXPECT_EQ(meshprep_cmd("report " + (dir_ / "nothing.stl").string()).exit_code, 3);
}

TEST(CliSchema, PrintsBothSchemas) {
  auto r = meshprep_cmd("schema job");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(json::parse(r.out)["$id"], "meshprep.job/1");
  r = meshprep_cmd("schema report");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(json::parse(r.out).dump().find("meshprep.report/1"), std::string::npos);
}

// The start-up re-exec onto huge-page malloc (service/malloc_setup.cpp) asks for it only once,
// never against the user's own GLIBC_TUNABLES choice, and only where glibc and the kernel have it.
TEST(MallocSetup, HugePageTunablesOnlyWhenUseful) {
  using meshprep::service::huge_page_tunables;
  const std::string thp = "always [madvise] never";
  EXPECT_EQ(huge_page_tunables(nullptr, false, "2.36", thp), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables("", false, "2.36", thp), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables("glibc.malloc.arena_max=2", false, "2.36", thp),
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables("glibc.malloc.hugetlb=0", false, "2.36", thp), "");  // the user's choice
  EXPECT_EQ(huge_page_tunables(nullptr, true, "2.36", thp), "");                     // already re-executed
  EXPECT_EQ(huge_page_tunables(nullptr, false, "2.34", thp), "");                    // tunable unknown
  EXPECT_EQ(huge_page_tunables(nullptr, false, "2.40", thp), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables(nullptr, false, "garbage", thp), "");
  EXPECT_EQ(huge_page_tunables(nullptr, false, "2.36", "always madvise [never]"), "");  // THP off
  EXPECT_EQ(huge_page_tunables(nullptr, false, "2.36", "[always] madvise never"), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables(nullptr, false, "2.36", ""), "");  // no THP in this kernel
}
