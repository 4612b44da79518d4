// Tests of the mesh core's geometric services: the Embree reference surface (closest points,
// rays, tie-breaking at sharp edges, bad input) and the triangle BVH / self-intersection test;
// the Context's progress scopes and the parallel loop that reports from its calling thread.
#include "pipeline/core/context.h"
#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/text.h"
#include "pipeline/core/triangle_bvh.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

using namespace meshprep;

namespace {

ReferenceSurface from_soup(const TriangleSoup& s) { return ReferenceSurface(s.positions, s.triangles); }

// Exact distance from p to the surface of the box [lo, hi].
double box_distance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  bool inside = true;
  double outside2 = 0, inside_min = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double below = lo[k] - p[k], above = p[k] - hi[k];
    if (below > 0 || above > 0) inside = false;
    const double out = std::max({below, above, 0.0});
    outside2 += out * out;
    inside_min = std::min({inside_min, p[k] - lo[k], hi[k] - p[k]});
  }
  return inside ? inside_min : std::sqrt(outside2);
}

}  // namespace

TEST(ReferenceSurface, BoxClosestPointIsExact) {
  const Vec3 lo(-0.5, 0.25, 1), hi(1.5, 2, 3.5);
  const ReferenceSurface ref = from_soup(test::box(lo, hi, 3));
  EXPECT_EQ(ref.face_count(), 6u * 9 * 2);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 6);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const ClosestPoint cp = ref.closest_point(p);
    ASSERT_TRUE(cp.found);
    const double expected = box_distance(p, lo, hi);
    EXPECT_NEAR(cp.distance, expected, 1e-9 * std::max(1.0, expected)) << p;
    EXPECT_NEAR((cp.point - p).norm(), cp.distance, 1e-12);
    EXPECT_NEAR(box_distance(cp.point, lo, hi), 0.0, 1e-12);  // the answer lies on the box
    EXPECT_NEAR(cp.normal.norm(), 1.0, 1e-12);
  }
}

TEST(ReferenceSurface, HintAndBoundAgreeWithPlainQuery) {
  const ReferenceSurface ref = from_soup(test::sphere({0, 0, 0}, 1, 3));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const ClosestPoint plain = ref.closest_point(p);
    ReferenceSurface::QueryOptions opt;
    opt.hint_face = static_cast<std::uint32_t>(i % ref.face_count());
    const ClosestPoint hinted = ref.closest_point(p, opt);
    EXPECT_NEAR(hinted.distance, plain.distance, 1e-12);
    const ClosestPoint bounded = ref.closest_point(p, plain.distance * 0.5);
    EXPECT_EQ(bounded.found, plain.distance == 0.0);
    EXPECT_TRUE(ref.closest_point(p, plain.distance * 1.01 + 1e-9).found);
  }
}

TEST(ReferenceSurface, SphereWithinTessellationError) {
  const int subdiv = 4;
  const ReferenceSurface ref = from_soup(test::sphere({1, 2, 3}, 2, subdiv));
  // The icosphere lies between its inradius and the sphere; its faces' angular radius is below
  // the edge length, so both distance and normal are within the tessellation error.
  double max_edge = 0;
  const auto& t = ref.triangles();
  for (std::size_t f = 0; f < ref.face_count(); ++f)
    for (int k = 0; k < 3; ++k) max_edge = std::max(max_edge, (ref.vertex(t[3 * f + k]) - ref.vertex(t[3 * f + (k + 1) % 3])).norm());
  const double sagitta = 2 - std::sqrt(4 - max_edge * max_edge / 3);  // circumradius of an equilateral face
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> r(0.5, 6);
  for (int i = 0; i < 1000; ++i) {
    Vec3 dir(g(rng), g(rng), g(rng));
    dir.normalize();
    const double radius = r(rng);
    const ClosestPoint cp = ref.closest_point(Vec3(1, 2, 3) + radius * dir);
    ASSERT_TRUE(cp.found);
    EXPECT_NEAR(cp.distance, std::abs(radius - 2), sagitta + 1e-12);
    EXPECT_LT(geom::rad_to_deg(geom::angle_between(cp.normal, dir)), geom::rad_to_deg(max_edge / 2) * 1.5);
  }
}

TEST(ReferenceSurface, RaysHitBoxAtAnalyticT) {
  const ReferenceSurface ref = from_soup(test::box({0, 0, 0}, {1, 1, 1}, 2));
  RayHit h = ref.intersect({0.3, 0.4, -1}, {0, 0, 1});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 1.0, 1e-12);
  EXPECT_NEAR(h.normal[2], -1.0, 1e-12);
  h = ref.intersect({0.3, 0.4, 0.5}, {1, 0, 0});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 0.7, 1e-12);
  EXPECT_NEAR(h.normal[0], 1.0, 1e-12);
  h = ref.intersect({0.3, 0.4, 0.5}, {0, 0, 2});  // t is in units of the direction
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 0.25, 1e-12);
  EXPECT_FALSE(ref.intersect({5, 5, 5}, {1, 0, 0}).hit);
  EXPECT_FALSE(ref.intersect({0.3, 0.4, -1}, {0, 0, 1}, 0, 0.5).hit);  // beyond t_max
}

TEST(ReferenceSurface, SharpEdgeTieTakesPreferredNormal) {
  const ReferenceSurface ref = from_soup(test::box({0, 0, 0}, {1, 1, 1}, 1));
  const Vec3 p(1.5, 1.5, 0.5);  // equally close to the x = 1 and y = 1 faces
  const Vec3 nx(1, 0, 0), ny(0, 1, 0);
  ReferenceSurface::QueryOptions opt;
  opt.preferred_normal = &nx;
  ClosestPoint cp = ref.closest_point(p, opt);
  EXPECT_NEAR(cp.distance, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(cp.normal[0], 1.0, 1e-12);
  opt.preferred_normal = &ny;
  cp = ref.closest_point(p, opt);
  EXPECT_NEAR(cp.normal[1], 1.0, 1e-12);
}

TEST(ReferenceSurface, ConcurrentQueriesMatchSerial) {
  const ReferenceSurface ref = from_soup(test::sphere({0, 0, 0}, 1, 4));
  const std::size_t n = 20000;
  std::vector<double> serial(n), parallel(n);
  auto point = [](std::size_t i) {
    const double a = 0.001 * static_cast<double>(i);
    return Vec3(1.7 * std::cos(a), 1.3 * std::sin(1.3 * a), 0.4 * std::cos(2.1 * a));
  };
  for (std::size_t i = 0; i < n; ++i) serial[i] = ref.closest_point(point(i)).distance;
  parallel_for_each_index(n, [&](std::size_t i) { parallel[i] = ref.closest_point(point(i)).distance; }, 64);
  EXPECT_EQ(serial, parallel);
}

TEST(ReferenceSurface, MeshConstructorSkipsDeletedFaces) {
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 1));
  mesh.delete_face(*mesh.faces().begin(), false);
  const ReferenceSurface ref(mesh);
  EXPECT_EQ(ref.face_count(), 11u);
  EXPECT_NEAR(ref.bbox_diagonal(), std::sqrt(3.0), 1e-12);
}

TEST(ReferenceSurface, EmptyAndBadInput) {
  const ReferenceSurface empty(std::vector<double>{}, std::vector<std::uint32_t>{});
  EXPECT_FALSE(empty.closest_point({0, 0, 0}).found);
  EXPECT_FALSE(empty.intersect({0, 0, 0}, {1, 0, 0}).hit);
  try {
    ReferenceSurface bad({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3});
    FAIL() << "index out of range accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::InvalidInput);
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos);
  }
  EXPECT_THROW(ReferenceSurface({0, 0, std::nan(""), 1, 0, 0, 0, 1, 0}, {0, 1, 2}), Error);
  EXPECT_THROW(ReferenceSurface({0, 0, 0, 1, 0}, {0, 1, 2}), Error);
}

TEST(TriangleBvh, OverlapQueryMatchesBruteForce) {
  const TriangleSoup s = test::sphere({0, 0, 0}, 1, 3);
  const TriangleBvh bvh(s.positions, s.triangles);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int q = 0; q < 100; ++q) {
    Aabb box;
    for (int k = 0; k < 3; ++k) {
      const double a = u(rng), b = u(rng);
      box.lo[k] = std::min(a, b);
      box.hi[k] = std::min(a, b) + 0.3 * std::abs(a - b);
    }
    std::size_t found = 0, expected = 0;
    bvh.for_each_overlap(box, [&](std::uint32_t) { ++found; });
    for (std::uint32_t f = 0; f < bvh.face_count(); ++f) expected += bvh.face_box(f).overlaps(box);
    EXPECT_EQ(found, expected);
  }
}

TEST(TriangleBvh, TriangleTriangleCases) {
  const double eps = 1e-10;
  using T = std::array<Vec3, 3>;
  const T base{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_TRUE(triangles_cross(base, T{Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), Vec3(0.3, 0.8, 0)}, eps));   // pierces
  EXPECT_FALSE(triangles_cross(base, T{Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)}, eps));           // parallel above
  EXPECT_FALSE(triangles_cross(base, T{Vec3(2, 2, -1), Vec3(2, 2, 1), Vec3(3, 2, 0)}, eps));          // far away
  EXPECT_FALSE(triangles_cross(base, T{Vec3(0.2, 0.2, 0), Vec3(0.2, 0.3, 1), Vec3(0.3, 0.2, 1)}, eps));  // touches
  EXPECT_TRUE(triangles_cross(base, T{Vec3(0.2, 0.2, 0), Vec3(2, 0.2, 0), Vec3(0.2, 2, 0)}, eps));    // coplanar overlap
  EXPECT_FALSE(triangles_cross(base, T{Vec3(1, 1, 0), Vec3(2, 1, 0), Vec3(1, 2, 0)}, eps));           // coplanar apart
  EXPECT_TRUE(triangles_cross(base, base, eps));                                                     // identical
}

TEST(TriangleBvh, SelfIntersections) {
  const TriangleSoup box = test::box({0, 0, 0}, {1, 1, 1}, 2);
  EXPECT_EQ(find_self_intersections(box.positions, box.triangles).pairs, 0u);
  const TriangleSoup sphere = test::sphere({0, 0, 0}, 1, 3);
  EXPECT_EQ(find_self_intersections(sphere.positions, sphere.triangles).pairs, 0u);
  // Two boxes overlapping in a corner region: their walls cross.
  const TriangleSoup two = test::concat(box, test::box({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}, 2));
  const SelfIntersections si = find_self_intersections(two.positions, two.triangles);
  EXPECT_GT(si.pairs, 0u);
  ASSERT_FALSE(si.examples.empty());
  EXPECT_LT(si.examples[0].first, box.triangle_count());  // pairs are (first box, second box)
  EXPECT_GE(si.examples[0].second, box.triangle_count());
  // A face mask: only pairs with a marked face, each once whether one or both are marked.
  std::vector<std::uint8_t> first(two.triangle_count(), 0), second(two.triangle_count(), 0), all(two.triangle_count(), 1);
  for (std::size_t f = 0; f < two.triangle_count(); ++f) (f < box.triangle_count() ? first : second)[f] = 1;
  EXPECT_EQ(find_self_intersections(two.positions, two.triangles, 0, &first).pairs, si.pairs);
  EXPECT_EQ(find_self_intersections(two.positions, two.triangles, 0, &second).pairs, si.pairs);
  EXPECT_EQ(find_self_intersections(two.positions, two.triangles, 0, &all).pairs, si.pairs);
  std::vector<std::uint8_t> none(two.triangle_count(), 0);
  EXPECT_EQ(find_self_intersections(two.positions, two.triangles, 0, &none).pairs, 0u);
  // A grid with one vertex dragged across its neighbours folds over coplanar-ly.
  TriangleSoup grid = test::grid(4, 4, 4, 4);
  EXPECT_EQ(find_self_intersections(grid.positions, grid.triangles).pairs, 0u);
  const std::size_t v = 1 * 5 + 1;
  grid.positions[3 * v] = 2.6;
  grid.positions[3 * v + 1] = 2.4;
  EXPECT_GT(find_self_intersections(grid.positions, grid.triangles).pairs, 0u);
  // A strip swept along the self-crossing curve (t² - 1, t³ - t) in the xz-plane passes
  // through itself along the y axis (t = ±1; the samples avoid t = ±1 exactly).
  TriangleSoup strip;
  const int n = 31;
  for (int i = 0; i < n; ++i) {
    const double t = -1.55 + 0.1 * i;
    for (double y : {0.0, 1.0}) strip.positions.insert(strip.positions.end(), {t * t - 1, y, t * t * t - t});
  }
  for (std::uint32_t i = 0; i + 1 < n; ++i)
    strip.triangles.insert(strip.triangles.end(), {2 * i, 2 * i + 2, 2 * i + 3, 2 * i, 2 * i + 3, 2 * i + 1});
  EXPECT_GT(find_self_intersections(strip.positions, strip.triangles).pairs, 0u);
}

// Text for JSON (issue 21): well-formed UTF-8 is recognised exactly (overlong forms, surrogates,
// code points past U+10FFFF and cut sequences are not), Latin-1 names are converted, other bytes
// are escaped, and every Error carries valid UTF-8 whatever bytes it was given.
TEST(Text, Utf8ValidityLatin1AndEscapes) {
  using meshprep::escape_invalid_utf8;
  using meshprep::is_valid_utf8;
  using meshprep::utf8_or_latin1;
  for (const char* ok : {"", "plain", "Geh\xc3\xa4use", "\xe2\x82\xac", "\xf0\x9f\x98\x80", "\xed\x9f\xbf", "\xf4\x8f\xbf\xbf"})
    EXPECT_TRUE(is_valid_utf8(ok)) << ok;
  for (const char* bad : {"Geh\xe4use", "\xc0\x80", "\xc1\xbf", "\xe0\x80\x80", "\xed\xa0\x80", "\xf0\x80\x80\x80",
                          "\xf4\x90\x80\x80", "\xf5\x80\x80\x80", "\xff", "\x80", "\xe2\x82", "a\xc3"})
    EXPECT_FALSE(is_valid_utf8(bad)) << bad;
  bool converted = true;
  EXPECT_EQ(utf8_or_latin1("Geh\xc3\xa4use", &converted), "Geh\xc3\xa4use");
  EXPECT_FALSE(converted);
  EXPECT_EQ(utf8_or_latin1("Geh\xe4use", &converted), "Geh\xc3\xa4use");
  EXPECT_TRUE(converted);
  EXPECT_EQ(utf8_or_latin1("B\xfcro \xff"), "B\xc3\xbcro \xc3\xbf");
  EXPECT_TRUE(is_valid_utf8(utf8_or_latin1("\x80\x9f\xa0\xff")));
  EXPECT_EQ(escape_invalid_utf8("ok \xc3\xa4 \xe4 \xff\xfe"), "ok \xc3\xa4 \\xE4 \\xFF\\xFE");
  EXPECT_EQ(escape_invalid_utf8("cut \xe2\x82"), "cut \\xE2\\x82");
  const meshprep::Error e(meshprep::ExitCode::InvalidInput, "Geh\xe4use.stl: line 3", "bad token 'x\xff'");
  EXPECT_TRUE(is_valid_utf8(e.where()));
  EXPECT_TRUE(is_valid_utf8(e.reason()));
  EXPECT_TRUE(is_valid_utf8(e.what()));
  EXPECT_EQ(e.where(), "Geh\\xE4use.stl: line 3");
  EXPECT_EQ(std::string(e.what()), "Geh\\xE4use.stl: line 3: bad token 'x\\xFF'");
}

// What a stage reports inside nested scopes reaches the callback mapped into the outer ranges
// and under the outermost name (the job's stage, not the stage run inside it); reports that
// would move the value by less than kProgressStep are dropped, the end of a range is not.
TEST(ContextProgress, ScopesMapNestedReportsAndKeepTheOutermostName) {
  Context ctx;
  std::vector<std::pair<std::string, double>> seen;
  ctx.set_progress_callback([&](std::string_view stage, double f) { seen.emplace_back(stage, f); });
  ctx.progress("clean", 0.5);  // no scope: the stage's own name and fraction
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0], (std::pair<std::string, double>("clean", 0.5)));
  seen.clear();
  {
    const ProgressScope step(ctx, 0.5, 0.75, "remesh");  // a job's third of four steps
    ASSERT_EQ(seen.size(), 1u);                          // a named scope reports its start
    EXPECT_EQ(seen[0], (std::pair<std::string, double>("remesh", 0.5)));
    {
      const ProgressScope inner(ctx, 0.0, 0.2, "features");  // remesh's feature detection: its start
      ctx.progress("features", 0.5);                         // (0.5 again) is dropped
    }
    ctx.progress("remesh", 0.6);
    ctx.progress("remesh", 0.6 + 1e-4);  // under kProgressStep of the callback's scale: dropped
    ctx.progress("remesh", 1.0);
  }
  const std::vector<std::pair<std::string, double>> expected = {
      {"remesh", 0.5}, {"remesh", 0.5 + 0.25 * 0.1}, {"remesh", 0.5 + 0.25 * 0.6}, {"remesh", 0.75}};
  ASSERT_EQ(seen.size(), expected.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].first, expected[i].first) << i;
    EXPECT_NEAR(seen[i].second, expected[i].second, 1e-12) << i;
  }
  seen.clear();
  ctx.progress("quality", 0.25);  // the scopes are gone: the stage's own range again
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0], (std::pair<std::string, double>("quality", 0.25)));
}

// The attempts of a retry loop fill the stage's range without overlap and never reach its end.
TEST(ContextProgress, AttemptSharesRiseAndStayBelowOne) {
  double previous_hi = 0;
  for (int k = 0; k < 40; ++k) {
    const auto [lo, hi] = attempt_share(k);
    EXPECT_EQ(lo, previous_hi) << k;
    EXPECT_GT(hi, lo) << k;
    EXPECT_LT(hi, 1.0) << k;
    previous_hi = hi;
  }
  EXPECT_EQ(attempt_share(0), (std::pair<double, double>(0.0, 0.7)));
}

// parallel_for_each_task with a report: every task runs once, every report comes from the
// calling thread, and the counts it sees only rise.
TEST(Parallel, TaskLoopReportsFromTheCallingThreadOnly) {
  constexpr int kTasks = 64;
  std::vector<std::atomic<int>> runs(kTasks);
  std::vector<int> reported;
  bool other_thread = false;
  const auto caller = std::this_thread::get_id();
  parallel_for_each_task(kTasks, [&](int i) {
    volatile double x = 0;
    for (int k = 0; k < 20000; ++k) x = x + std::sqrt(double(k + i));
    runs[i].fetch_add(1);
  }, [&](int done) {
    other_thread = other_thread || std::this_thread::get_id() != caller;
    reported.push_back(done);
  });
  for (int i = 0; i < kTasks; ++i) EXPECT_EQ(runs[i].load(), 1) << i;
  EXPECT_FALSE(other_thread);
  ASSERT_FALSE(reported.empty());  // TBB's caller always runs a part of the range itself
  EXPECT_TRUE(std::is_sorted(reported.begin(), reported.end()));
  EXPECT_LE(reported.back(), kTasks);
}
