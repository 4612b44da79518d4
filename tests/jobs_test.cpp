// Whole jobs with the remesh, isosurface and wrap stages: the bundled milling example, CAD exports
// through clean → features → remesh, dirty meshes wrapped, a CT volume extracted. Each is judged
// by our report and by OpenFOAM's surfaceCheck (skipped when not installed); real meshes come from
// ../shared/data/meshes (skipped when absent).
#include "io/mesh_io.h"
#include "tests/support/foam.h"
#include "tests/support/foam_expect.h"
#include "tests/support/jobs.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

// Runs `job` in `dir` as <name>.json; its outputs are set to <name>.stl and <name>.report.json.
JobRun run_job(const TempDir& dir, const std::string& name, json job) { return meshprep::test::run_job_in(MESHPREP_BINARY, dir.path(), name, std::move(job)); }

void expect_closed_manifold(const json& report) {
  EXPECT_EQ(report["topology"]["closed"], true);
  EXPECT_EQ(report["topology"]["manifold"], true);
  EXPECT_EQ(report["topology"]["boundary_edges"], 0);
  EXPECT_EQ(report["topology"]["nonmanifold_edges"], 0);
  EXPECT_EQ(report["triangle_quality"]["degenerate_faces"], 0);
}

#define REQUIRE_SHARED(name)                                                 \
  if (!fs::exists(kShared / (name))) GTEST_SKIP() << "no " << (kShared / (name)) << " (../shared absent)"

}  // namespace

// The bundled milling job: a block minus a ball-end path, a flat-end path and a drilled hole.
TEST(Example, MillingJobKeepsItsRidgesAndSurfaceCheckAcceptsIt) {
  TempDir out("milling");
  const JobRun run = run_example(MESHPREP_BINARY, kRepo / "examples/milling.json", out.path(), "milling");
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump();
  const json& report = run.report;
  expect_closed_manifold(report);
  EXPECT_EQ(report["topology"]["components"], 1);
  const json& iso = report["stages"][0]["details"];
  EXPECT_GT(iso["surface"]["edge_points"].get<int>(), 500);  // the ridges the tools leave
  EXPECT_GT(iso["surface"]["corner_points"].get<int>(), 4);
  // Against the exact surface: normals right almost everywhere, distance well under a cell.
  const json& exact = report["exact_deviation"];
  EXPECT_LT(exact["area_fraction_over_5deg"].get<double>(), 0.002) << exact.dump(2);
  EXPECT_LT(exact["max_distance_rel"].get<double>(), 0.005) << exact.dump(2);
  EXPECT_NE(read_text(out / "out/milling.report.html").find("against the exact CSG surface"), std::string::npos);
  expect_surface_check_accepts(run.mesh);
}

// Planar, cylindrical and spherical parts at 64 cells: Extended Marching Cubes against plain
// Marching Cubes (feature_angle_deg 180) on the same exact Hermite data.
TEST(Isosurface, FeaturePointsRemoveTheNormalNoiseOfMarchingCubes) {
  TempDir dir("emc_vs_mc");
  const json csg = json::parse(R"({"difference": [
      {"union": [{"box": {"min": [0,0,0], "max": [4,3,2]}}, {"sphere": {"center": [4,1.5,1], "radius": 1.2}}]},
      {"cylinder": {"a": [1.5,1.5,-1], "b": [1.5,1.5,3], "radius": 0.7}}]})");
  double share[2] = {0, 0}, dist[2] = {0, 0};
  for (int mc = 0; mc < 2; ++mc) {
    const JobRun run = run_job(dir, mc ? "mc" : "emc",
                               {{"input", {{"csg", csg}}},
                                {"stages", {{{"type", "isosurface"}, {"resolution", 64},
                                             {"feature_angle_deg", mc ? 180 : 30}}}}});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    expect_closed_manifold(run.report);
    EXPECT_EQ(run.report["topology"]["genus"], 1);
    share[mc] = run.report["exact_deviation"]["area_fraction_over_5deg"];
    dist[mc] = run.report["exact_deviation"]["max_distance_rel"];
  }
  // Measured: EMC 0.22 %, MC 6.7 % of the area more than 5 degrees off; distance 0.20 % / 0.48 %.
  EXPECT_LT(share[0], 0.003);
  EXPECT_GT(share[1], 0.03);
  EXPECT_GT(share[1], 10 * share[0]);
  EXPECT_LT(dist[0], 0.005);
  EXPECT_LT(dist[0], dist[1]);
}

TEST(Isosurface, BadCsgIsAnInvalidJobWithPointers) {
  TempDir dir("bad_csg");
  const JobRun run = run_job(dir, "bad",
                             {{"input", {{"csg", {{"union", {{{"sphre", {{"center", {0, 0, 0}}, {"radius", 1}}}},
                                                             {{"cylinder", {{"a", {0, 0, 0}}, {"b", {0, 0, 1}}, {"radius", -2}}}}}}}}}},
                              {"stages", {{{"type", "isosurface"}, {"resolution", 100000}}}}});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("/input/csg/union/0/sphre"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("did you mean 'sphere'"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("/input/csg/union/1/cylinder/radius"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("/stages/0/resolution"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(run.mesh));
}

// A grid over its cap is a resource limit (exit 5) that names the parameter's JSON Pointer (issue
// 21: exit-5 grid errors named only "grid"): isosurface and wrap, by voxel_size.
TEST(Isosurface, GridOverItsCapNamesItsParameter) {
  TempDir dir("grid_cap");
  JobRun run = run_job(dir, "iso", {{"input", {{"csg", {{"sphere", {{"center", {0, 0, 0}}, {"radius", 1}}}}}}},
                                    {"stages", {{{"type", "isosurface"}, {"voxel_size", 1e-4}}}}});
  EXPECT_EQ(run.exit_code, 5) << run.err;
  EXPECT_NE(run.err.find("/stages/0/voxel_size"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(run.mesh));
  // max_faces is checked from the grid crossings, before the band and cells take their memory
  // (resolution 2048 with max_faces 1 took 3.5 GB before it was refused).
  run = run_job(dir, "faces", {{"input", {{"csg", {{"sphere", {{"center", {0, 0, 0}}, {"radius", 1}}}}}}},
                               {"stages", {{{"type", "isosurface"}, {"resolution", 512}, {"max_faces", 1}}}}});
  EXPECT_EQ(run.exit_code, 5) << run.err;
  EXPECT_NE(run.err.find("/stages/0/max_faces"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("at least"), std::string::npos) << run.err;
  meshprep::io::write_mesh(meshprep::test::box({0, 0, 0}, {1, 1, 1}, 2), dir / "box.stl");
  run = run_job(dir, "wrap", {{"input", {{"path", (dir / "box.stl").string()}}},
                              {"stages", {{{"type", "wrap"}, {"voxel_size", 1e-4}}}}});
  EXPECT_EQ(run.exit_code, 5) << run.err;
  EXPECT_NE(run.err.find("/stages/0/voxel_size"), std::string::npos) << run.err;
}

// Sampled volumes: a CT scan (raw) and an NRRD ball.
TEST(Isosurface, CtToothVolumeGivesAClosedSurface) {
  REQUIRE_SHARED("tooth_103x94x161_uint8.raw");
  TempDir dir("tooth");
  const JobRun run = run_job(
      dir, "tooth",
      {{"input", {{"volume", {{"path", (kShared / "tooth_103x94x161_uint8.raw").string()}, {"dims", {103, 94, 161}},
                              {"type", "uint8"}, {"iso", 100}}}}},
       {"stages", {{{"type", "isosurface"}}}}});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_closed_manifold(run.report);
  EXPECT_EQ(run.report["input"]["kind"], "volume");
  EXPECT_GT(run.report["topology"]["faces"].get<int>(), 50000);
}

TEST(Isosurface, NrrdBallGivesOneClosedSphere) {
  REQUIRE_SHARED("BallBinary30x30x30.nrrd");
  TempDir dir("ball");
  const JobRun run = run_job(dir, "ball",
                             {{"input", {{"volume", {{"path", (kShared / "BallBinary30x30x30.nrrd").string()}, {"iso", 0.5}}}}},
                              {"stages", {{{"type", "isosurface"}}}}});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_closed_manifold(run.report);
  EXPECT_EQ(run.report["topology"]["components"], 1);
  EXPECT_EQ(run.report["topology"]["genus"], 0);
  expect_surface_check_accepts(run.mesh);
}

// Wrapping dirty meshes into one closed surface.
TEST(Wrap, BrokenPrintModelBecomesClosedAndSurfaceCheckAcceptsIt) {
  REQUIRE_SHARED("thingi10k_1038439.stl");
  TempDir dir("wrap_thingi");
  const JobRun run = run_job(dir, "thingi",
                             {{"input", (kShared / "thingi10k_1038439.stl").string()},
                              {"stages", {{{"type", "wrap"}, {"resolution", 256}}}},
                              {"gates", {{"closed", true}, {"manifold", true}}}});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump(2);
  expect_closed_manifold(run.report);
  expect_surface_check_accepts(run.mesh);
}

TEST(Wrap, MotorBikeBecomesClosedAndSurfaceCheckAcceptsIt) {
  REQUIRE_SHARED("motorBike.obj.gz");
  TempDir dir("wrap_moto");
  const JobRun run = run_job(dir, "moto",
                             {{"input", (kShared / "motorBike.obj.gz").string()},
                              {"stages", {{{"type", "wrap"}, {"resolution", 256}}}},
                              {"gates", {{"closed", true}, {"manifold", true}}}});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump(2);
  expect_closed_manifold(run.report);
  const json& wrap = run.report["stages"][0]["details"];
  EXPECT_GT(wrap["dexels"]["disagreeing_vertices"].get<int>(), 0);  // the input is dirty: the vote mattered
  expect_surface_check_accepts(run.mesh);
}

// CAD exports through clean → features → remesh: regular triangles, features kept, closed.
TEST(Remesh, FandiskJobIsRegularClosedAndSurfaceCheckAcceptsIt) {
  REQUIRE_SHARED("fandisk.off");
  TempDir dir("remesh_fandisk");
  const JobRun run = run_job(dir, "fandisk",
                             {{"input", (kShared / "fandisk.off").string()},
                              {"stages", {{{"type", "clean"}}, {{"type", "features"}}, {{"type", "remesh"}}}},
                              {"gates", {{"closed", true}, {"manifold", true}, {"max_self_intersections", 0}}}});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.summary.dump(2);
  expect_closed_manifold(run.report);
  const json& r = run.report["stages"][2]["details"];
  // Measured: min angle 29.7 deg away from corners (input 17.1 overall), valence-6 share 0.82.
  EXPECT_GT(r["min_angle_non_corner_deg"].get<double>(), 25);
  EXPECT_GT(r["valence6_share"].get<double>(), 0.78);
  EXPECT_GT(r["feature_edges_out"].get<int>(), 0);
  EXPECT_LT(run.report["distance"]["hausdorff_rel"].get<double>(), 0.003);
  EXPECT_EQ(run.report["topology"]["genus"], 0);
  expect_surface_check_accepts(run.mesh);
}

TEST(Remesh, WheelPartJobKeepsTopologyAndSurfaceCheckAcceptsIt) {
  REQUIRE_SHARED("091_wheel_assembly_part.stl");
  TempDir dir("remesh_wheel");
  const json stages = {{{"type", "clean"}}, {{"type", "features"}}};
  const JobRun before = run_job(dir, "cleaned", {{"input", (kShared / "091_wheel_assembly_part.stl").string()}, {"stages", stages}});
  ASSERT_EQ(before.exit_code, 0) << before.err;
  json with_remesh = stages;
  with_remesh.push_back({{"type", "remesh"}});
  const JobRun run = run_job(dir, "wheel", {{"input", (kShared / "091_wheel_assembly_part.stl").string()}, {"stages", with_remesh}});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_closed_manifold(run.report);
  EXPECT_EQ(run.report["topology"]["genus"], before.report["topology"]["genus"]);
  EXPECT_EQ(run.report["topology"]["components"], before.report["topology"]["components"]);
  // Measured: valence-6 share 0.42 -> 0.77 (the CAD export is all fans and strips).
  EXPECT_GT(run.report["valence"]["valence6_share"].get<double>(),
            before.report["valence"]["valence6_share"].get<double>() + 0.25);
  // Measured: min angle 28.8 deg away from corners (was 0.38 before the narrow chamfers and
  // fillet run-outs were folded and close corners merged). Overall 3.95 deg: the angle between
  // two feature lines (dihedral 40 and 49 deg) leaving one corner, which the corner's face has to
  // take (4.4 before clean's repairs were bounded together, which leaves that corner's slivers
  // as exported; 10.0 before the first round flipped slivers between its split passes, which
  // moved the lines' vertices; 0.37 before the folding). Hausdorff against the file as read:
  // 1.3e-3 (8.4e-3 before clean's bound held for its repairs together).
  const json& r = run.report["stages"][2]["details"];
  EXPECT_GT(r["min_angle_non_corner_deg"].get<double>(), 25);
  EXPECT_GT(r["min_angle_deg"].get<double>(), 3.5);
  EXPECT_GT(r["released_feature_edges"].get<int>(), 0);
  EXPECT_GT(r["merged_fixed_vertices"].get<int>(), 0);
  EXPECT_LT(run.report["distance"]["hausdorff_rel"].get<double>(), 0.003);
  expect_surface_check_accepts(run.mesh);
}
