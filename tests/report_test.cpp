// The report's serialisation: JSON keys the job runner and gates rely on, null for non-finite
// numbers, and the HTML page (inline SVG histograms, every report string escaped).
#include "pipeline/core/reference_surface.h"
#include "pipeline/quality.h"
#include "report/report_html.h"
#include "report/report_json.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

using namespace meshprep;
using nlohmann::json;

namespace {

json box_report(bool with_reference) {
  const Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 2));
  const ReferenceSurface ref(mesh);
  Context ctx;
  return report::quality_to_json(compute_quality(mesh, QualityParams{}, with_reference ? &ref : nullptr, ctx));
}

}  // namespace

TEST(ReportJson, KeysTheRunnerReads) {
  const json j = box_report(true);
  for (const char* key : {"vertices", "edges", "faces", "components", "boundary_edges", "boundary_loops",
                          "nonmanifold_edges", "nonmanifold_vertices", "orientation_consistent",
                          "self_intersecting_pairs", "closed", "manifold", "volume"})
    EXPECT_TRUE(j["topology"].contains(key)) << key;
  EXPECT_EQ(j["topology"]["faces"], 48);
  EXPECT_EQ(j["topology"]["closed"], true);
  EXPECT_NEAR(j["topology"]["volume"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["normal_jump"]["feature"]["count"], 24);
  EXPECT_EQ(j["normal_jump"]["feature"]["histogram"]["counts"][90], 24);
  EXPECT_EQ(j["normal_jump"]["non_feature"]["histogram"]["bin_width_deg"], 1.0);
  EXPECT_EQ(j["normal_deviation"]["p95_deg"], 0.0);
  EXPECT_TRUE(j["normal_deviation"]["by_class"].contains("blend"));
  EXPECT_LE(j["distance"]["hausdorff"].get<double>(), 1e-12);
  EXPECT_TRUE(j["distance"].contains("reference_bbox_diagonal"));
  EXPECT_NEAR(j["triangle_quality"]["min_angle_deg"].get<double>(), 45, 1e-9);
  EXPECT_TRUE(j["triangle_quality"].contains("count_aspect_above_100"));
  EXPECT_TRUE(j["valence"]["interior_histogram"].is_object());
  EXPECT_TRUE(j["time_s"].is_number());
  // Optional path: write the report for an external schema check (scripts or CI).
  if (const char* out = std::getenv("MESHPREP_REPORT_SAMPLE")) std::ofstream(out) << j.dump(2);
}

TEST(ReportJson, NoReferenceAndNonFiniteBecomeNull) {
  const json j = box_report(false);
  EXPECT_TRUE(j["normal_deviation"].is_null());
  EXPECT_TRUE(j["distance"].is_null());
  EXPECT_TRUE(report::finite_or_null(NAN).is_null());
  EXPECT_TRUE(report::finite_or_null(INFINITY).is_null());
  // An open mesh has no volume; an empty one yields no NaN anywhere.
  Context ctx;
  const json e = report::quality_to_json(compute_quality(Mesh(), QualityParams{}, nullptr, ctx));
  EXPECT_TRUE(e["topology"]["volume"].is_null());
  EXPECT_EQ(e.dump().find("nan"), std::string::npos);
}

TEST(ReportHtml, HistogramsAndEscaping) {
  json report = box_report(true);
  report["schema"] = "meshprep.report/1";
  report["job"] = {{"name", "<script>alert('job')</script>"}};
  report["tool"] = {{"name", "meshprep"}, {"version", "0.1.0"}};
  report["input"] = {{"path", "parts/a&b.stl"}};
  report["stages"] = json::array({{{"type", "clean"}, {"time_s", 0.5}, {"faces_in", 50}, {"faces_out", 48},
                                   {"details", {{"region", "<script>"}, {"<img src=x onerror=alert(1)>", 3}}}}});
  report["gates"] = json::array({{{"name", "closed"}, {"value", true}, {"limit", true}, {"passed", true}},
                                 {{"name", "min_angle_deg"}, {"value", 45}, {"limit", 50}, {"passed", false}}});
  const std::string html = report::render_report_html(report);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;"), std::string::npos);
  EXPECT_NE(html.find("a&amp;b.stl"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("Normal jump, feature edges"), std::string::npos);
  EXPECT_NE(html.find("Normal deviation"), std::string::npos);
  EXPECT_NE(html.find("Minimum angle per face"), std::string::npos);
  EXPECT_NE(html.find("Valence, interior vertices"), std::string::npos);
  EXPECT_NE(html.find("1 of 2 gates failed"), std::string::npos);
  EXPECT_NE(html.find("<td>clean</td>"), std::string::npos);
  // Missing sections are tolerated.
  const std::string bare = report::render_report_html(json::object());
  EXPECT_NE(bare.find("</html>"), std::string::npos);
  EXPECT_EQ(report::render_report_html(json("not an object")).find("<svg"), std::string::npos);
}
