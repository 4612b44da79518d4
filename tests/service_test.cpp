// The job runner in-process (service/job_runner.h), as `meshprep serve` runs it: the progress a
// job reports comes from the stages' own loops, mapped into the job's share done, under the name
// of the job's stage that runs.
#include "config/job_spec.h"
#include "io/mesh_io.h"
#include "service/job_runner.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

using namespace meshprep;
using nlohmann::json;

namespace {

using Reports = std::vector<std::pair<std::string, double>>;  // (stage, job's share done) as the callback got them

// Runs `job` (written as dir/job.json) in-process, recording its progress reports.
Reports run_recording_progress(const json& job, const test::TempDir& dir) {
  const config::JobSpec spec = config::parse_job(job.dump(), dir / "job.json");
  Context ctx;
  Reports seen;
  ctx.set_progress_callback([&](std::string_view stage, double f) { seen.emplace_back(stage, f); });
  const service::JobOutcome outcome = service::run_job(spec, ctx);
  EXPECT_FALSE(outcome.error) << outcome.error->message;
  EXPECT_EQ(outcome.report["status"], "succeeded");
  return seen;
}

std::vector<double> fractions_of(const Reports& seen, const std::string& stage) {
  std::vector<double> out;
  for (const auto& [name, f] : seen)
    if (name == stage) out.push_back(f);
  return out;
}

}  // namespace

// Issue 19: the service showed 0.5 and "features" for the 18 s of a remesh (remesh runs the
// feature detector inside, which renamed the stage, and reported only after whole rounds).
TEST(JobProgress, RisesWithinRemeshUnderItsOwnName) {
  test::TempDir dir("job_progress");
  io::write_mesh(test::box({0, 0, 0}, {1, 1, 1}, 4), dir / "box.stl");
  constexpr int kIterations = 24;
  const json job = {{"version", 1},
                    {"input", {{"path", "box.stl"}}},
                    {"stages", {{{"type", "clean"}}, {{"type", "remesh"}, {"iterations", kIterations}, {"target_edge_length_rel", 0.04}}}},
                    {"output", {{"mesh", "out.stl"}, {"report", "report.json"}}}};
  const Reports seen = run_recording_progress(job, dir);

  // The stages in order, each named by the job (never "features"), the job's share only rising;
  // first the input's own figures (report.input_quality), at 0.
  std::vector<std::string> names;
  for (const auto& [name, f] : seen)
    if (names.empty() || names.back() != name) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"input", "clean", "remesh", "quality"}));
  for (const double f : fractions_of(seen, "input")) EXPECT_EQ(f, 0.0);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].second, seen[i - 1].second) << i;
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().second, 0.0);
  EXPECT_EQ(seen.back().second, 1.0);

  // Remesh is the second of three equal steps: [1/3, 2/3]. Its rounds report after each of their
  // four phases, each step larger than the Context's kProgressStep, so none is dropped.
  const std::vector<double> remesh = fractions_of(seen, "remesh");
  ASSERT_FALSE(remesh.empty());
  EXPECT_NEAR(remesh.front(), 1.0 / 3, 1e-12);
  EXPECT_LE(remesh.back(), 2.0 / 3 + 1e-12);
  const auto inside = std::count_if(remesh.begin(), remesh.end(), [](double f) { return f > 1.0 / 3 && f < 2.0 / 3; });
  EXPECT_GE(inside, 4 * kIterations);
}

// An isosurface stage reports from its parallel loops: the dexels slab by slab (the first half of
// the stage), the extraction's cell chunks, so a big grid does not sit at one value.
TEST(JobProgress, IsosurfaceReportsFromItsSlabs) {
  test::TempDir dir("job_progress_iso");
  const json job = {{"version", 1},
                    {"input", {{"csg", {{"difference", {{{"box", {{"min", {0, 0, 0}}, {"max", {60, 40, 20}}}}},
                                                         {{"cylinder", {{"a", {30, 20, -1}}, {"b", {30, 20, 21}}, {"radius", 4}}}}}}}}}},
                    {"stages", {{{"type", "isosurface"}, {"resolution", 96}}}},
                    {"output", {{"mesh", "out.stl"}, {"report", "report.json"}}}};
  const std::vector<double> iso = fractions_of(run_recording_progress(job, dir), "isosurface");
  ASSERT_FALSE(iso.empty());
  EXPECT_TRUE(std::is_sorted(iso.begin(), iso.end()));
  // The stage is [0, 1/2] of the job and its dexels [0, 1/2] of the stage: the slabs report in
  // (0, 1/4), at least once per axis from the calling thread (TBB's caller runs a part of every
  // loop; a first report under kProgressStep is dropped, so two axes at least).
  const auto from_slabs = std::count_if(iso.begin(), iso.end(), [](double f) { return f > 0 && f < 0.25; });
  EXPECT_GE(from_slabs, 2);
  // The extraction in (1/4, 1/2): its band (0.2), its cell chunks up to 0.5, the soup (0.7).
  const auto from_cells = std::count_if(iso.begin(), iso.end(), [](double f) { return f > 0.25 && f < 0.5; });
  EXPECT_GE(from_cells, 3);
}
