// Whole jobs on real meshes (../shared/data/meshes; skipped when absent) and on the bundled
// example, judged by our report and by OpenFOAM's surfaceCheck, the CFD community's own judge of
// a surface (skipped when OpenFOAM is not installed).
#include "tests/support/foam.h"
#include "tests/support/foam_expect.h"
#include "tests/support/jobs.h"
#include "tests/support/process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;
using meshprep::test::expect_surface_check_accepts;
using meshprep::test::have_surface_check;
using meshprep::test::JobRun;
using meshprep::test::run_example;
using meshprep::test::run_job_file;
using meshprep::test::read_text;
using meshprep::test::run_command;
using meshprep::test::foam_surface_check;
using meshprep::test::FoamVerdict;
using meshprep::test::TempDir;
using meshprep::test::write_text;
using nlohmann::json;

namespace {

const fs::path kShared = MESHPREP_SHARED_MESHES;
const fs::path kRepo = fs::path(MESHPREP_TEST_DATA).parent_path().parent_path();
JobRun run_clean_job(const fs::path& input, const std::string& clean_params = "", const std::string& gates = "{}") {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() / ("meshprep_integration_" + std::to_string(::getpid())) /
                       (input.stem().string() + "_" + std::to_string(n++));
  fs::remove_all(dir);
  const std::string job = R"({"version": 1, "input": {"path": ")" + input.string() +
                          R"("}, "stages": [{"type": "clean")" + clean_params +
                          R"(}], "output": {"mesh": "out.stl", "format": "stl_ascii", "report": "report.json"},
                          "gates": )" + gates + "}";
  write_text(dir / "job.json", job);
  return run_job_file(MESHPREP_BINARY, dir / "job.json", dir / "report.json", dir / "out.stl");
}

fs::path shared_mesh(const std::string& name) { return kShared / name; }

#define REQUIRE_SHARED(name)                                                          \
  if (!fs::exists(shared_mesh(name))) GTEST_SKIP() << "no " << shared_mesh(name) << " (../shared absent)"

}  // namespace

TEST(Example, BundledBracketJobGivesAClosedMeshSurfaceCheckAccepts) {
  TempDir out("example");
  const JobRun run = run_example(MESHPREP_BINARY, kRepo / "examples/bracket_clean.json", out.path(), "bracket_clean");
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump();
  const json& report = run.report;
  EXPECT_EQ(report["topology"]["closed"], true);
  EXPECT_EQ(report["topology"]["manifold"], true);
  EXPECT_EQ(report["topology"]["components"], 1);
  EXPECT_GT(report["topology"]["volume"].get<double>(), 0);
  const json& clean = report["stages"][0]["details"];
  EXPECT_EQ(clean["opposite_duplicate_faces_removed"], 1);  // the export's flipped repeated face
  // The face collapsed to a point has a repeated vertex once welded: counted when the mesh is built.
  EXPECT_EQ(report["input"]["build"]["invalid_faces_skipped"], 1);
  // Four CAD face groups stay four STL solids (snappyHexMesh patches).
  const std::string stl = read_text(run.mesh);
  for (const char* solid : {"solid top", "solid bottom", "solid sides", "solid bore"})
    EXPECT_NE(stl.find(solid), std::string::npos) << solid;
  expect_surface_check_accepts(run.mesh);
}

// The main example: the bundled filleted block through clean -> features -> resample_blends ->
// remesh. All twelve fillets (r = 3) are resampled, the strips show the two spikes, the output is
// closed and manifold without self-intersections, and surfaceCheck accepts it.
TEST(Example, BundledFilletedBlockChainResamplesEveryFillet) {
  TempDir out("example_blends");
  const JobRun run = run_example(MESHPREP_BINARY, kRepo / "examples/filleted_block.json", out.path(), "filleted_block");
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump();
  const json& report = run.report;
  EXPECT_EQ(report["topology"]["closed"], true);
  EXPECT_EQ(report["topology"]["manifold"], true);
  EXPECT_EQ(report["topology"]["self_intersecting_pairs"], 0);
  const json& blends = report["stages"][2]["details"];
  ASSERT_EQ(report["stages"][2]["type"], "resample_blends");
  EXPECT_EQ(blends["blends_detected"], 12);
  EXPECT_EQ(blends["blends_resampled"], 12);
  EXPECT_GE(blends["two_spike_share"].get<double>(), 0.95);
  for (const json& b : blends["blends"]) EXPECT_NEAR(b["radius"].get<double>(), 3.0, 0.03) << b.dump();
  EXPECT_GT(report["stages"][3]["details"]["locked_faces"].get<int>(), 0);
  expect_surface_check_accepts(run.mesh);
}

// Profile replacement through the CLI, the bundled example examples/filleted_block_sharp.json:
// the block with "profile": "sharp" becomes the sharp 40 x 30 x 12 block (its volume exactly), closed, manifold, no self-intersection, every
// fillet and corner replaced, and surfaceCheck accepts it. The remesh after it keeps the box: it
// follows the stage's target surface (the sharp box), not the job's reference (the rounded input).
TEST(Example, BundledFilletedBlockSharpensToTheBox) {
  TempDir out("example_sharp");
  const JobRun run = run_example(MESHPREP_BINARY, kRepo / "examples/filleted_block_sharp.json", out.path(), "filleted_block_sharp");
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump();
  const json& report = run.report;
  const json& t = report["topology"];
  EXPECT_EQ(t["closed"], true);
  EXPECT_EQ(t["manifold"], true);
  EXPECT_EQ(t["self_intersecting_pairs"], 0);
  EXPECT_NEAR(t["volume"].get<double>(), 40.0 * 30.0 * 12.0, 1e-6 * 40 * 30 * 12);
  const json& blends = report["stages"][2]["details"];
  EXPECT_EQ(blends["profiles_replaced"], 12);
  EXPECT_EQ(blends["vertex_blends_replaced"], 8);
  ASSERT_EQ(report["stages"][3]["type"], "remesh");
  EXPECT_LT(report["stages"][3]["details"]["max_distance"].get<double>(), 1e-9 * 40);
  expect_surface_check_accepts(run.mesh);
}

// Profile replacement on a real CAD part introduces no self-intersection: the crossing pairs of
// clean -> features -> resample_blends (sharp, then chamfer) equal those clean alone leaves.
TEST(RealParts, ProfileReplacementAddsNoCrossings) {
  REQUIRE_SHARED("091_wheel_assembly_part.stl");
  TempDir dir("profile_crossings");
  auto crossings = [&](const json& stages, const std::string& name) {
    const json job = {{"version", 1},
                      {"input", {{"path", shared_mesh("091_wheel_assembly_part.stl").string()}}},
                      {"stages", stages},
                      {"output", {{"mesh", name + ".stl"}, {"report", name + ".json"}}}};
    write_text(dir / (name + ".job.json"), job.dump());
    const JobRun run = run_job_file(MESHPREP_BINARY, dir / (name + ".job.json"), dir / (name + ".json"), dir / (name + ".stl"));
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return run.report["topology"]["self_intersecting_pairs"].get<int>();
  };
  const json clean = json::array({{{"type", "clean"}}, {{"type", "features"}}});
  const int base = crossings(clean, "clean");
  for (const char* profile : {"sharp", "chamfer"}) {
    json stages = clean;
    stages.push_back({{"type", "resample_blends"}, {"profile", profile}});
    EXPECT_LE(crossings(stages, profile), base) << profile;
  }
}

// The issue-15 chain on real filleted parts: clean -> features -> resample_blends -> remesh gives
// a closed, manifold mesh surfaceCheck accepts, with at least one blend resampled.
class BlendChain : public ::testing::TestWithParam<const char*> {};

TEST_P(BlendChain, ResampledPartIsClosedAndSurfaceCheckAcceptsIt) {
  REQUIRE_SHARED(GetParam());
  TempDir dir("blend_chain");
  const json job = {{"version", 1},
                    {"input", {{"path", shared_mesh(GetParam()).string()}}},
                    {"stages", json::array({{{"type", "clean"}}, {{"type", "features"}}, {{"type", "resample_blends"}}, {{"type", "remesh"}}})},
                    {"output", {{"mesh", "out.stl"}, {"format", "stl_ascii"}, {"report", "report.json"}}},
                    {"gates", {{"closed", true}, {"manifold", true}}}};
  write_text(dir / "job.json", job.dump());
  const JobRun run = run_job_file(MESHPREP_BINARY, dir / "job.json", dir / "report.json", dir / "out.stl");
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump(2);
  const json& blends = run.report["stages"][2]["details"];
  std::printf("%s: %d blends detected, %d resampled, two-spike %.3f, remesh min angle %.2f\n", GetParam(),
              blends["blends_detected"].get<int>(), blends["blends_resampled"].get<int>(), blends["two_spike_share"].get<double>(),
              run.report["stages"][3]["details"]["min_angle_deg"].get<double>());
  EXPECT_GE(blends["blends_resampled"].get<int>(), 1);
  EXPECT_EQ(run.report["topology"]["nonmanifold_edges"], 0);
  expect_surface_check_accepts(run.mesh);
}

INSTANTIATE_TEST_SUITE_P(RealParts, BlendChain, ::testing::Values("091_wheel_assembly_part.stl", "abc3.stl", "fandisk.off"),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (auto& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

// CAD exports: a clean job must give what surfaceCheck calls closed with no illegal triangles.
class CadExport : public ::testing::TestWithParam<const char*> {};

TEST_P(CadExport, CleanGivesAClosedLegalSurface) {
  REQUIRE_SHARED(GetParam());
  const JobRun run = run_clean_job(shared_mesh(GetParam()), "", R"({"closed": true, "manifold": true})");
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump(2);
  EXPECT_EQ(run.report["topology"]["nonmanifold_edges"], 0);
  EXPECT_EQ(run.report["topology"]["boundary_edges"], 0);
  expect_surface_check_accepts(run.mesh);
}

INSTANTIATE_TEST_SUITE_P(RealMeshes, CadExport,
                         ::testing::Values("abc8.stl", "abc3.stl", "091_wheel_assembly_part.stl", "ahmed_body.stl",
                                           "flange.stl.gz", "fandisk.off", "block.off"),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (auto& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

// Issue 16: our topology figures are OpenFOAM's. surfaceCheck counts edges by the positions of
// their ends; the halfedge mesh cuts a non-manifold edge into copies, which the report counted as
// boundary edges (motorBike after clean: 5487 against surfaceCheck's 2662) and as separate
// components (30 against 4 parts). On cleaned shared meshes, open, non-manifold and closed:
// boundary edges, edges of more than two faces, parts, zones and closedness agree, and so does
// the smallest triangle quality (OpenFOAM's measure, which CFD meshing wants at 0.1 or more).
class SurfaceCheckAgreement : public ::testing::TestWithParam<const char*> {};

TEST_P(SurfaceCheckAgreement, TopologyOfTheCleanedMesh) {
  REQUIRE_SHARED(GetParam());
  if (!have_surface_check()) GTEST_SKIP() << "OpenFOAM's surfaceCheck not installed";
  const JobRun run = run_clean_job(shared_mesh(GetParam()));
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.err;
  const json& t = run.report["topology"];
  const FoamVerdict sc = foam_surface_check(run.mesh);
  std::printf("%s: boundary %d / %lld, >2 faces %d / %lld, parts %d / %lld, zones %d / %lld, closed %d / %d (ours / surfaceCheck); "
              "surfaceCheck min quality %.3g\n", GetParam(), t["boundary_edges"].get<int>(), sc.one_face_edges,
              t["nonmanifold_edges"].get<int>(), sc.multi_face_edges, t["connected_parts"].get<int>(), sc.parts,
              t["components"].get<int>(), sc.zones, int(t["closed"].get<bool>()), int(sc.closed), sc.min_quality);
  EXPECT_EQ(t["closed"].get<bool>(), sc.closed);
  EXPECT_EQ(t["boundary_edges"].get<long long>(), sc.one_face_edges);
  EXPECT_EQ(t["nonmanifold_edges"].get<long long>(), sc.multi_face_edges);
  EXPECT_EQ(t["connected_parts"].get<long long>(), sc.parts);
  EXPECT_EQ(t["components"].get<long long>(), sc.zones);
  EXPECT_TRUE(sc.no_illegal) << sc.log;
  // OpenFOAM's triangle quality, as surfaceCheck prints it (6 digits, from the STL's rounded points).
  const double q = run.report["triangle_quality"]["min_quality"].get<double>();
  std::printf("  min triangle quality: ours %.6g, surfaceCheck %.6g\n", q, sc.min_quality);
  EXPECT_NEAR(q, sc.min_quality, 1e-3 * sc.min_quality + 1e-12);
}

INSTANTIATE_TEST_SUITE_P(SharedMeshes, SurfaceCheckAgreement,
                         ::testing::Values("motorBike.obj.gz", "propeller.obj.gz", "bunny000.ply", "thingi10k_1038439.stl",
                                           "091_wheel_assembly_part.stl", "elk.off"),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (auto& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

TEST(MotorBike, CleanFinishesAndReportsDuplicatesAndNonManifoldEdges) {
  REQUIRE_SHARED("motorBike.obj.gz");
  const JobRun run = run_clean_job(shared_mesh("motorBike.obj.gz"));
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.err;
  const json& input = run.report["input"];
  EXPECT_EQ(input["triangles"], 331653);
  EXPECT_EQ(input["regions"], 67);
  const json& clean = run.report["stages"][0]["details"];
  // SOURCES.md: 67,326 duplicate faces (double-sided or shadow parts), 100,089 non-manifold edges.
  EXPECT_GE(clean["duplicate_faces_removed"].get<int>(), 60000) << clean.dump(2);
  EXPECT_GT(clean["nonmanifold_edges_found"].get<int>(), 0) << clean.dump(2);
  // Splitting leaves the halfedge mesh manifold; the report counts non-manifold edges
  // geometrically (by endpoint positions), so edges where parts still touch after the split stay
  // visible there, far fewer than found.
  EXPECT_EQ(input["build"]["nonmanifold_edges"], 100089);  // as read, before duplicates go
  EXPECT_LT(clean["nonmanifold_edges_found"].get<int>(), 2000);  // what is left once they are gone
  EXPECT_LE(run.report["topology"]["nonmanifold_edges"].get<int>(), clean["nonmanifold_edges_found"].get<int>());
  // Every face kept its region: each region that still has faces is a solid in the output.
  std::size_t regions_with_faces = 0;
  for (const auto& r : run.report["regions"]) regions_with_faces += r["faces"].get<int>() > 0;
  EXPECT_GT(regions_with_faces, 40u);
  const std::string stl = read_text(run.mesh);
  std::size_t solids = 0;
  for (std::size_t p = stl.find("endsolid "); p != std::string::npos; p = stl.find("endsolid ", p + 1)) ++solids;
  EXPECT_EQ(solids, regions_with_faces);
}

TEST(BrokenPrint, CleanClosesItAndReportsSelfIntersections) {
  REQUIRE_SHARED("thingi10k_1038439.stl");
  // SOURCES.md: 6 components, 184 boundary edges, hundreds of self-intersections.
  const JobRun run = run_clean_job(shared_mesh("thingi10k_1038439.stl"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json& clean = run.report["stages"][0]["details"];
  EXPECT_GT(clean["vertices_welded"].get<int>(), 0);  // the cracks are welded shut
  EXPECT_EQ(run.report["topology"]["boundary_edges"], 0);
  EXPECT_EQ(run.report["topology"]["components"], 6);
  EXPECT_GT(clean["degenerate_faces_removed"].get<int>(), 1000);
  // Repairs that would make new crossings are not done, and the repairs together stay within
  // their bound, 1e-3 of the diagonal, against the input as read (issue 16): 175 of 1370
  // degenerate faces stay (74 with crossings checked but not the sum of the changes, 2 with
  // neither), and the output has 488 crossing pairs (796 in the input).
  EXPECT_LE(clean["degenerate_faces_remaining"].get<int>(), 200);
  EXPECT_EQ(clean["degenerate_crossings_made"], 0);
  EXPECT_EQ(clean["degenerate_faces_beyond_bound"], 0);
  EXPECT_EQ(run.report["reference"]["source"], "input as read");
  EXPECT_LE(run.report["distance"]["hausdorff_rel"].get<double>(), 1e-3);
  // Self-intersections are reported, not hidden.
  EXPECT_GT(run.report["topology"]["self_intersecting_pairs"].get<int>(), 100);
  EXPECT_LT(run.report["topology"]["self_intersecting_pairs"].get<int>(), 796);
}

TEST(RawScan, BunnyScanKeepsItsOutlineAndFillsSmallHoles) {
  REQUIRE_SHARED("bunny000.ply");
  const JobRun plain = run_clean_job(shared_mesh("bunny000.ply"));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const json& clean = plain.report["stages"][0]["details"];
  EXPECT_EQ(clean["unreferenced_vertices_removed"], 11);  // SOURCES.md: 11 unreferenced vertices
  EXPECT_EQ(plain.report["topology"]["closed"], false);
  EXPECT_EQ(plain.report["topology"]["nonmanifold_edges"], 0);
  // Bow-tie vertices are split; the copies still touch, which the report shows.
  EXPECT_EQ(plain.report["topology"]["nonmanifold_vertices"], clean["nonmanifold_vertices_split"]);
  const JobRun filled = run_clean_job(shared_mesh("bunny000.ply"), R"(, "fill_holes": true, "max_hole_edges": 50)");
  ASSERT_EQ(filled.exit_code, 0) << filled.err;
  const json& fill = filled.report["stages"][0]["details"];
  EXPECT_GT(fill["holes_filled"].get<int>(), 0);
  EXPECT_EQ(filled.report["topology"]["boundary_loops"], 1);  // the scan's outline stays open
  EXPECT_LT(filled.report["topology"]["boundary_edges"].get<int>(), plain.report["topology"]["boundary_edges"].get<int>());
}
