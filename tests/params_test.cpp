// Every parameter table (pipeline/core/params.h), walked at each bound and just past it: the
// job parser (`meshprep validate`) and the stage itself (`meshprep run`) give the same verdict,
// and both name the same JSON Pointer. Also: the schema carries each row's range and default,
// and every result field appears in the report's stage details.
#include "config/job_spec.h"
#include "config/stages.h"
#include "pipeline/clean.h"
#include "pipeline/decimate.h"
#include "pipeline/features.h"
#include "pipeline/quality.h"
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "pipeline/wrap.h"
#include "pipeline/isosurface.h"
#include "report/report_json.h"
#include "report/result_json.h"
#include "service/solid_input.h"
#include "service/stage_runner.h"
#include "support/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace meshprep;
using nlohmann::json;

// Values at and just past the ends of a range (and 0 / -1 for the special cases).
std::vector<double> probes(const ParamRange& r, bool integer) {
  std::vector<double> v = {0, -1};
  const double step_lo = integer ? 1 : std::max(1e-9, std::abs(r.min) * 1e-6);
  const double step_hi = integer ? 1 : std::max(1e-9, std::abs(r.max) * 1e-6);
  if (std::isfinite(r.min)) v.insert(v.end(), {r.min, r.min - step_lo, r.min + step_lo});
  if (std::isfinite(r.max)) v.insert(v.end(), {r.max, r.max + step_hi, r.max - step_hi});
  if (!std::isfinite(r.max)) v.push_back(1e6);
  return v;
}

// The verdict of `meshprep validate`: the JSON Pointers of its problems. Stage "quality" means
// the job's `quality` section (the report's parameters); "isosurface" runs on a CSG input.
std::vector<std::string> validate_pointers(const std::string& type, const std::string& field, const json& value) {
  json job = {{"version", 1}, {"input", {{"path", "in.stl"}}}, {"output", {{"mesh", "out.stl"}, {"report", "out.json"}}}};
  if (type == "quality") {
    job["stages"] = json::array();
    job["quality"] = {{field, value}};
  } else {
    job["stages"] = {{{"type", type}, {field, value}}};
  }
  if (type == "isosurface") job["input"] = {{"csg", {{"sphere", {{"center", {0, 0, 0}}, {"radius", 1}}}}}};
  try {
    config::parse_job(job.dump(), "/tmp/params_test/job.json");
    return {};
  } catch (const config::JobSpecError& e) {
    std::vector<std::string> out;
    for (const auto& d : e.diagnostics().items()) out.push_back(d.pointer);
    return out;
  }
}

// The verdict of the stage on a small closed mesh when the job gets that far: the Error's `where`
// (a JSON Pointer through service::run_stage), or nullopt when the stage accepted the params and
// started (the context is cancelled, so it stops at once).
template <class P>
std::optional<std::string> stage_pointer(const std::string& type, const P& params) {
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 2));
  Context ctx;
  try {
    if constexpr (std::is_same_v<P, QualityParams>) {
      // The report has no cancellation point before its work, but it is quick on 48 faces.
      compute_quality(mesh, params, nullptr, ctx);
      return std::nullopt;
    } else {
      ctx.request_cancel();
      service::SolidInput solid;  // for the isosurface stage
      solid.csg = std::make_shared<CsgTree>(CsgTree{csg::Node{csg::Sphere{}}});
      service::run_stage(config::StageSpec{type, params, "/stages/0"}, mesh, ctx, &solid);
    }
  } catch (const Cancelled&) {
    return std::nullopt;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::InvalidJob) << type << ": " << e.what();
    // compute_quality names "quality.<field>"; the job's section is /quality.
    const std::string prefix = "quality.";
    if (type == "quality" && e.where().rfind(prefix, 0) == 0) return "/quality/" + e.where().substr(prefix.size());
    return e.where();
  }
  ADD_FAILURE() << type << ": the stage ran to the end on a cancelled context";
  return std::nullopt;
}

template <class P>
void sweep(const std::string& type, const ParamTable<P>& table) {
  std::size_t probed = 0;
  for (const auto& f : table.fields()) {
    if (!f.is_number()) continue;
    const bool integer = !std::holds_alternative<double P::*>(f.member);
    for (double x : probes(f.range, integer)) {
      if (integer && x < 0 && std::holds_alternative<std::size_t P::*>(f.member)) continue;  // not representable
      P p{};
      std::visit([&](auto m) {
        using T = std::remove_reference_t<decltype(p.*m)>;
        if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) p.*m = static_cast<T>(x);
      }, f.member);
      const json value = integer ? json(static_cast<long long>(x)) : json(x);
      const auto pointers = validate_pointers(type, f.name, value);
      const std::string expected = (type == "quality" ? "/quality/" : "/stages/0/") + f.name;
      const auto violations = table.violations(p);
      // What the parser and the table say agree.
      EXPECT_EQ(pointers.empty(), violations.empty()) << type << "." << f.name << " = " << x;
      // Each problem is named at the probed field, or at the field of a rule it broke.
      for (const auto& ptr : pointers) {
        bool at_rule = false;
        for (const auto& r : table.rules())
          at_rule = at_rule || ptr == expected.substr(0, expected.size() - f.name.size()) + r.field;
        EXPECT_TRUE(ptr == expected || at_rule) << ptr << " for " << type << "." << f.name << " = " << x;
      }
      // What the stage says agrees, with the same pointer. (A rule may name another field.)
      const auto where = stage_pointer(type, p);
      EXPECT_EQ(where.has_value(), !pointers.empty()) << type << "." << f.name << " = " << x;
      if (where && !pointers.empty()) {
        EXPECT_EQ(*where, pointers.front()) << type << "." << f.name << " = " << x;
      }
      ++probed;
    }
  }
  EXPECT_GT(probed, 10u) << type;
}

TEST(ParamTables, CleanAgreesAtEveryBound) { sweep("clean", clean_param_table()); }
TEST(ParamTables, FeaturesAgreesAtEveryBound) { sweep("features", features_param_table()); }
TEST(ParamTables, DecimateAgreesAtEveryBound) { sweep("decimate", decimate_param_table()); }
TEST(ParamTables, RemeshAgreesAtEveryBound) { sweep("remesh", remesh_param_table()); }
TEST(ParamTables, ResampleBlendsAgreesAtEveryBound) { sweep("resample_blends", resample_blends_param_table()); }
TEST(ParamTables, WrapAgreesAtEveryBound) { sweep("wrap", wrap_param_table()); }
TEST(ParamTables, IsosurfaceAgreesAtEveryBound) { sweep("isosurface", isosurface_stage_param_table()); }
TEST(ParamTables, QualityAgreesAtEveryBound) { sweep("quality", quality_param_table()); }

// The bug that started this: 180 passed validate and failed run.
TEST(ParamTables, FeatureAngle180IsOneVerdict) {
  EXPECT_TRUE(validate_pointers("features", "angle_deg", 180).empty());
  FeaturesParams f;
  f.angle_deg = 180;
  EXPECT_FALSE(stage_pointer("features", f).has_value());
  EXPECT_EQ(validate_pointers("features", "angle_deg", 180.5), std::vector<std::string>{"/stages/0/angle_deg"});
  RemeshParams r;
  r.feature_angle_deg = 180;
  EXPECT_FALSE(stage_pointer("remesh", r).has_value());
}

TEST(ParamTables, RulesNameTheirField) {
  FeaturesParams f;
  f.angle_deg = 50;
  f.max_angle_deg = 40;
  const auto where = stage_pointer("features", f);
  ASSERT_TRUE(where.has_value());
  EXPECT_EQ(*where, "/stages/0/max_angle_deg");
  json stage = {{"type", "features"}, {"angle_deg", 50}, {"max_angle_deg", 40}};
  json job = {{"version", 1}, {"input", {{"path", "in.stl"}}}, {"stages", {stage}}, {"output", {{"mesh", "out.stl"}, {"report", "out.json"}}}};
  try {
    config::parse_job(job.dump(), "/tmp/params_test/job.json");
    ADD_FAILURE() << "max_angle_deg < angle_deg passed validate";
  } catch (const config::JobSpecError& e) {
    ASSERT_EQ(e.diagnostics().items().size(), 1u);
    EXPECT_EQ(e.diagnostics().items()[0].pointer, "/stages/0/max_angle_deg");
  }
}

TEST(ParamTables, SchemaCarriesRangeDefaultAndUnit) {
  const json schema = config::stage_schemas();
  bool found = false;
  for (const auto& s : schema["oneOf"]) {
    if (s["properties"]["type"]["const"] != "features") continue;
    const auto& a = s["properties"]["angle_deg"];
    EXPECT_EQ(a["minimum"], 0);
    EXPECT_EQ(a["maximum"], 180);
    EXPECT_EQ(a["default"], FeaturesParams{}.angle_deg);
    EXPECT_NE(a["description"].get<std::string>().find("[deg]"), std::string::npos);
    found = true;
  }
  EXPECT_TRUE(found);
}

TEST(ParamTables, OneDefaultPerConcept) {
  // decimate's corners never move; 50 is its measured exception (decimate.h).
  EXPECT_EQ(DecimateParams{}.corner_angle_deg, 50);
  EXPECT_EQ(RemeshParams{}.corner_angle_deg, FeaturesParams{}.corner_angle_deg);
  EXPECT_EQ(DecimateParams{}.feature_angle_deg, FeaturesParams{}.angle_deg);
  EXPECT_EQ(RemeshParams{}.feature_angle_deg, FeaturesParams{}.angle_deg);
  EXPECT_EQ(QualityParams{}.feature_angle_deg, FeaturesParams{}.angle_deg);
}

TEST(ParamTables, AbsoluteLengthWinsOverRelative) {
  EXPECT_EQ(resolve_length(0.5, 0.01, 10), 0.5);
  EXPECT_EQ(resolve_length(0, 0.01, 10), 0.1);
  // features.min_line_length follows the same rule as every other pair.
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 2));
  Context ctx;
  FeaturesParams p;
  p.min_line_length = 0.25;
  p.min_line_length_rel = 0.5;
  EXPECT_DOUBLE_EQ(detect_features(mesh, p, ctx).min_line_length_used, 0.25);
}

// Aggregate member count (brace-initialisation with as many convertible values as it takes).
struct AnyValue {
  template <class T>
  operator T() const;
};
template <class T, class... A>
constexpr std::size_t member_count() {
  if constexpr (requires { T{A{}..., AnyValue{}}; })
    return member_count<T, A..., AnyValue>();
  else
    return sizeof...(A);
}

template <class R>
void expect_every_member_reported() {
  EXPECT_EQ(report::result_field_count<R>(), member_count<R>()) << typeid(R).name();
  const json j = report::result_json(R{});
  const json s = report::result_schema<R>();
  EXPECT_EQ(j.size(), report::result_field_count<R>());
  for (const auto& [k, v] : j.items()) EXPECT_TRUE(s["properties"].contains(k)) << k;
}

TEST(ResultTables, EveryMemberIsReported) {
  expect_every_member_reported<CleanResult>();
  expect_every_member_reported<FeaturesResult>();
  expect_every_member_reported<DecimateResult>();
  expect_every_member_reported<RemeshResult>();
  expect_every_member_reported<ResampleBlendsResult>();
  expect_every_member_reported<BlendReport>();
  expect_every_member_reported<CurvatureStats>();
  expect_every_member_reported<ValueHistogram>();
}

TEST(ResultTables, ComputedFieldsOnceMissingAreReported) {
  EXPECT_TRUE(report::result_json(CleanResult{}).contains("vertices_welded_tolerance"));
  EXPECT_TRUE(report::result_json(DecimateResult{})["achieved_max_error"].is_null());
  EXPECT_TRUE(report::result_json(FeaturesResult{})["curvature"].is_null());
}

}  // namespace

namespace {

TEST(ResultTables, ExtractionMembersAreReported) {
  expect_every_member_reported<IsosurfaceResult>();
  expect_every_member_reported<IsosurfaceStageResult>();
  expect_every_member_reported<MeshDexelStats>();
  expect_every_member_reported<WrapResult>();
  expect_every_member_reported<Grid>();
  EXPECT_TRUE(report::result_json(IsosurfaceResult{}).contains("rejected_feature_points"));
}

TEST(ResultTables, ShippedReportSchemaIsGenerated) {
  const std::filesystem::path shipped =
      std::filesystem::path(MESHPREP_TEST_DATA).parent_path().parent_path() / "config" / "report.schema.json";
  std::ifstream in(shipped);
  ASSERT_TRUE(in) << shipped;
  const json file = json::parse(in);
  EXPECT_EQ(file, report::report_schema())
      << "config/report.schema.json is stale: regenerate with `meshprep schema report > config/report.schema.json`";
  EXPECT_TRUE(file["$defs"]["stage_details"]["clean"]["properties"].contains("vertices_welded_tolerance"));
}

}  // namespace
