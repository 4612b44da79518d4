// Honest measurement (issue 16): a job's default reference is its input as read, so the report
// measures every stage, clean included; normal deviation is orientation-free against a reference
// whose faces have no outside (open, inconsistently wound, non-manifold or inside out), and the
// report says how much of the result faces against it; remesh and decimate follow their own input
// unless the job says `"project_onto": "reference"`. Exact answers from boxes and spheres.
#include "io/mesh_io.h"
#include "tests/support/jobs.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using meshprep::TriangleSoup;
using meshprep::Vec3;
using meshprep::test::JobRun;
using meshprep::test::TempDir;
using nlohmann::json;

namespace {

JobRun run_job(const TempDir& dir, const std::string& name, json job) {
  return meshprep::test::run_job_in(MESHPREP_BINARY, dir.path(), name, std::move(job));
}

fs::path write(const TempDir& dir, const std::string& name, const TriangleSoup& soup) {
  const fs::path path = dir.path() / name;
  meshprep::io::write_mesh(soup, path);
  return path;
}

// Every k-th face reversed (k = 1: all).
TriangleSoup reverse_every(TriangleSoup soup, std::size_t k) {
  for (std::size_t t = 0; t < soup.triangle_count(); t += k) std::swap(soup.triangles[3 * t + 1], soup.triangles[3 * t + 2]);
  return soup;
}

double max_radius(const fs::path& stl) {
  const TriangleSoup s = meshprep::io::read_mesh(stl);
  double r = 0;
  for (std::size_t v = 0; v < s.vertex_count(); ++v) {
    const auto p = s.vertex(v);
    r = std::max(r, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
  }
  return r;
}

const json& deviation(const JobRun& run) { return run.report["normal_deviation"]; }

}  // namespace

// A speck beside a box, dropped by clean: against the cleaned mesh the report said 0; against
// the file as read it says exactly how far the removed speck was.
TEST(DefaultReference, IsTheInputAsReadSoCleanIsMeasured) {
  TempDir dir("reference_as_read");
  for (double gap : {0.5, 2.0, 5.0}) {
    const TriangleSoup speck = meshprep::test::box({1 + gap, 0, 0}, {1 + gap + 0.01, 0.01, 0.01});
    const fs::path input = write(dir, "speck_input.stl", meshprep::test::concat(meshprep::test::box({0, 0, 0}, {1, 1, 1}, 4), speck));
    const json stages = {{{"type", "clean"}, {"min_component_faces", 20}}, {{"type", "features"}}};
    const JobRun run = run_job(dir, "speck", {{"input", input.string()}, {"stages", stages}});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.report["stages"][0]["details"]["components_removed"], 1);
    EXPECT_EQ(run.report["reference"]["source"], "input as read");
    EXPECT_EQ(run.report["reference"]["faces"], 192 + 12);
    const json& d = run.report["distance"];
    // The speck's far corner is gap + 0.01 from the box (STL floats); the box itself is unchanged.
    EXPECT_NEAR(d["backward_max"].get<double>(), gap + 0.01, 1e-6) << gap;
    EXPECT_NEAR(d["forward_max"].get<double>(), 0, 1e-12) << gap;
    EXPECT_NEAR(d["hausdorff"].get<double>(), gap + 0.01, 1e-6) << gap;
    // The same file named as the reference gives the same figures.
    const JobRun named = run_job(dir, "speck_named", {{"input", input.string()}, {"reference", input.string()}, {"stages", stages}});
    ASSERT_EQ(named.exit_code, 0) << named.err;
    EXPECT_DOUBLE_EQ(named.report["distance"]["hausdorff"].get<double>(), d["hausdorff"].get<double>());
  }
}

// A box with every k-th face wound the other way (a CAD export's flipped faces), run without
// clean: the reference has no outside, so the angles are between lines (0 here, the faces lie on
// the box), and the share of the result facing against the reference is that of the flipped faces.
TEST(Orientation, InconsistentReferenceIsMeasuredOrientationFree) {
  TempDir dir("reference_inconsistent");
  for (std::size_t k : {10u, 4u, 2u}) {
    const TriangleSoup box = meshprep::test::box({0, 0, 0}, {1, 1, 1}, 4);
    const fs::path input = write(dir, "flipped_input.stl", reverse_every(box, k));
    const JobRun run = run_job(dir, "flipped", {{"input", input.string()}, {"stages", {{{"type", "features"}}}}});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const json& nd = deviation(run);
    EXPECT_EQ(nd["orientation_free"], true) << k;
    EXPECT_EQ(nd["reference_consistent"], false) << k;
    EXPECT_NE(nd["reference_orientation"].get<std::string>().find("wound the same way"), std::string::npos);
    EXPECT_LT(nd["max_deg"].get<double>(), 1e-6) << k;  // 180° per flipped face before folding
    // The output keeps the file's windings, as does the reference: nothing faces against it.
    EXPECT_NEAR(nd["opposed_area_fraction"].get<double>(), 0, 1e-12) << k;

    // Cleaned (oriented outward), it faces against the reference's flipped faces only.
    const JobRun cleaned = run_job(dir, "flipped_clean", {{"input", input.string()}, {"stages", {{{"type", "clean"}}}}});
    ASSERT_EQ(cleaned.exit_code, 0) << cleaned.err;
    const double flipped = std::ceil(double(box.triangle_count()) / double(k)) / double(box.triangle_count());
    EXPECT_NEAR(deviation(cleaned)["opposed_area_fraction"].get<double>(), flipped, 1e-9) << k;
    EXPECT_LT(deviation(cleaned)["max_deg"].get<double>(), 1e-6) << k;
  }
}

// Closed and outward: signed angles as before; closed but inside out: orientation-free, and a
// cleaned (turned outward) result is reported as facing against it, which a gate can catch.
TEST(Orientation, InsideOutReferenceIsReportedAndGated) {
  TempDir dir("reference_inside_out");
  for (int n : {1, 3}) {
    const TriangleSoup box = meshprep::test::box({0, 0, 0}, {2, 1, 1}, n);
    const fs::path good = write(dir, "box_input.stl", box);
    const JobRun plain = run_job(dir, "box", {{"input", good.string()}, {"stages", {{{"type", "clean"}}}}});
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_EQ(deviation(plain)["orientation_free"], false);
    EXPECT_EQ(deviation(plain)["reference_orientation"], "closed, consistently oriented, outward");
    EXPECT_EQ(deviation(plain)["opposed_area_fraction"], 0.0);

    const fs::path inverted = write(dir, "inverted_input.stl", reverse_every(box, 1));
    const json gates = {{"max_opposed_area_fraction", 0.5}};
    const JobRun run = run_job(dir, "inverted", {{"input", inverted.string()}, {"stages", {{{"type", "clean"}}}}, {"gates", gates}});
    EXPECT_EQ(run.exit_code, 1) << run.err;  // gates failed, outputs written
    const json& nd = deviation(run);
    EXPECT_EQ(nd["orientation_free"], true);
    EXPECT_EQ(nd["reference_consistent"], true);
    EXPECT_NE(nd["reference_orientation"].get<std::string>().find("inward"), std::string::npos);
    EXPECT_NEAR(nd["opposed_area_fraction"].get<double>(), 1.0, 1e-12);
    EXPECT_LT(nd["max_deg"].get<double>(), 1e-6);
    EXPECT_NE(run.err.find("faces against the reference"), std::string::npos) << run.err;
    EXPECT_EQ(run.report["topology"]["volume"].get<double>() > 0, true);  // clean turned it outward
  }
}

// A sphere remeshed with a job reference of another radius: by default remesh and decimate keep
// to their input (the report then shows the offset); only project_onto "reference" moves them.
TEST(ProjectOnto, RemeshAndDecimateFollowTheirInputUnlessAsked) {
  TempDir dir("project_onto");
  const fs::path input = write(dir, "sphere_input.stl", meshprep::test::sphere({0, 0, 0}, 1, 4));
  for (double radius : {1.02, 1.05, 1.1}) {
    const fs::path ref = write(dir, "reference_input.stl", meshprep::test::sphere({0, 0, 0}, radius, 5));
    for (const char* onto : {"input", "reference"}) {
      const json remesh = {{"type", "remesh"}, {"target_edge_length", 0.08}, {"project_onto", onto}};
      const JobRun run = run_job(dir, "remesh", {{"input", input.string()}, {"reference", ref.string()}, {"stages", {remesh}}});
      ASSERT_EQ(run.exit_code, 0) << run.err;
      const bool to_ref = std::string(onto) == "reference";
      EXPECT_NEAR(max_radius(run.mesh), to_ref ? radius : 1.0, 2e-3) << onto << " " << radius;
      const double h = run.report["distance"]["hausdorff"].get<double>();
      if (to_ref) EXPECT_LT(h, 0.01) << radius;
      else EXPECT_NEAR(h, radius - 1.0, 0.01) << radius;

      json decimate = {{"type", "decimate"}, {"target_ratio", 0.25}, {"project_onto", onto}};
      const JobRun dec = run_job(dir, "decimate", {{"input", input.string()}, {"reference", ref.string()}, {"stages", {decimate}}});
      ASSERT_EQ(dec.exit_code, 0) << dec.err;
      const json& achieved = dec.report["stages"][0]["details"]["achieved_max_error"];
      // Measured against the reference only when asked (without a bound: null otherwise).
      if (to_ref) {
        ASSERT_TRUE(achieved.is_number());
        EXPECT_GT(achieved.get<double>(), radius - 1.0 - 1e-3) << radius;
      } else {
        EXPECT_TRUE(achieved.is_null()) << achieved;
      }
    }
  }
}
