// Blend resampling side by side (issue 15): at one target edge length L per input,
//   (1) meshprep detect_features + remesh (target_edge_length = L),
//   (2) meshprep detect_features + resample_blends (size = L) + remesh (same L; the fishbone
//       strips, f:blend, stay locked),
//   (3) CGAL's Polygon_mesh_processing::isotropic_remeshing at L (5.5; detect_sharp_edges at 30°
//       feeding edge_is_constrained_map, as bench/remesh_bench.cpp does),
// each with its face count (so equal-face comparisons can be read off too), the blend-class
// normal deviation (area-weighted p95 and max, degrees), the two-spike share, the smallest angle
// and the wall time. Blend class: on the analytic inputs (rounded boxes from
// tests/support/blend_shapes.h, a torus) the exact surface — each face sampled at its centroid and
// halfway from it to each corner, a sample on the box counted when two (fillet) or three (corner
// sphere) coordinates are outside the inner box, every torus sample counted; on the wheel part
// (shared meshes) the quality report's blend class against a reference surface of the input.
// Then the SPEED line on a ~1M-face torus and on the wheel part: detect_features +
// resample_blends against two remesh iterations at the same L (target: ratio <= 1; printed only,
// never asserted).
// Usage: resample_blends_bench [speed_torus_nu=1448 (torus 4/1 of nu x nu/4 quads, ~1M faces; 0 = skip)]
//                              [iterations=10 (remesh and CGAL rounds of the table)] [only=(all): inputs whose name contains this]
// MESHPREP_BENCH_ASPECT=a sets row (2)'s max_aspect_ratio (default 3): the trade-off between the
// blend p95 at equal faces and the smallest angle.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/cgal_remesh.h"
#include "io/mesh_io.h"
#include "pipeline/clean.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "pipeline/features.h"
#include "pipeline/quality.h"
#include "pipeline/quality/detail.h"  // reference_face_classes: the quality report's own blend class, for the wheel's two-spike share
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "tests/support/blend_shapes.h"
#include "tests/support/shapes.h"

using namespace meshprep;

namespace {


// Non-deleted faces.
std::size_t count_faces(const Mesh& m) {
  std::size_t n = 0;
  for ([[maybe_unused]] auto f : m.faces()) ++n;
  return n;
}

constexpr double kTolDeg = 0.25;  // the two-spike tolerance (blend_jump_figure's default)

// An exact surface: its unit normal near q, and the class of q — for the rounded box the number
// of coordinates outside the inner box [-a, a]^3 (2 = fillet, 3 = corner sphere, fewer = flat);
// the torus is all "fillet" (2).
using test::curved_deviation;
using Exact = test::ExactSurface;
using test::rounded_box_surface;
using test::torus_surface;
using Deviation = test::CurvedDeviation;

Vec3 face_normal(const Mesh& m, FaceHandle f) {
  auto it = m.cfv_iter(f);
  const Vec3 x = m.point(*it), y = m.point(*++it), z = m.point(*++it);
  return geom::triangle_normal(x, y, z);
}
Vec3 face_centroid(const Mesh& m, FaceHandle f) {
  auto it = m.cfv_iter(f);
  const Vec3 x = m.point(*it), y = m.point(*++it), z = m.point(*++it);
  return (x + y + z) / 3;
}

// The "same figure for the isotropic remesh": the share of the interior edges whose two
// faces both lie in the blend region (in_blend per face) whose normal jump is within 0.25° of 0
// or of `step_deg` (the profile step resample_blends used on that input) — what
// blend_jump_figure(mesh).share measures on the resampled strips. Negative when no edge counts.
double two_spike_share(const Mesh& m, const std::vector<char>& in_blend, double step_deg) {
  std::size_t edges = 0, spikes = 0;
  for (auto e : m.edges()) {
    if (m.is_boundary(e)) continue;
    const FaceHandle f0 = m.face_handle(m.halfedge_handle(e, 0)), f1 = m.face_handle(m.halfedge_handle(e, 1));
    if (!in_blend[static_cast<std::size_t>(f0.idx())] || !in_blend[static_cast<std::size_t>(f1.idx())]) continue;
    ++edges;
    const double jump = geom::rad_to_deg(geom::angle_between(face_normal(m, f0), face_normal(m, f1)));
    if (jump <= kTolDeg || std::abs(jump - step_deg) <= kTolDeg) ++spikes;
  }
  return edges ? double(spikes) / double(edges) : -1;
}

// Per face (by handle index): centroid on a fillet of the exact surface (class 2).
std::vector<char> fillet_faces(const Mesh& m, const Exact& s) {
  std::vector<char> in(static_cast<std::size_t>(m.n_faces()), 0);
  for (auto f : m.faces()) {
    const std::size_t i = static_cast<std::size_t>(f.idx());
    if (i >= in.size()) in.resize(i + 1, 0);
    in[i] = s.out(face_centroid(m, f)) == 2;
  }
  return in;
}

// Faces whose centroid is on a blend of the exact surface (a fillet or a corner sphere): the
// face budget each row spends on the blends.
std::size_t blend_face_count(const Mesh& m, const Exact& s) {
  std::size_t n = 0;
  for (auto f : m.faces()) n += s.out(face_centroid(m, f)) >= 2;
  return n;
}

// Per face (by handle index): centroid's closest reference face is of the quality report's Blend class.
std::vector<char> reference_blend_faces(const Mesh& m, const ReferenceSurface& ref, const std::vector<RegionClass>& classes) {
  std::vector<char> in(static_cast<std::size_t>(m.n_faces()), 0);
  for (auto f : m.faces()) {
    const std::size_t i = static_cast<std::size_t>(f.idx());
    if (i >= in.size()) in.resize(i + 1, 0);
    const ClosestPoint cp = ref.closest_point(face_centroid(m, f));
    in[i] = cp.found && classes[cp.face] == RegionClass::Blend;
  }
  return in;
}

double min_angle_deg(const Mesh& m) {
  double a = 180;
  for (auto f : m.faces()) {
    auto it = m.cfv_iter(f);
    const Vec3 x = m.point(*it), y = m.point(*++it), z = m.point(*++it);
    a = std::min(a, geom::rad_to_deg(geom::triangle_angles(x, y, z).min()));
  }
  return a;
}

struct Run {
  Mesh mesh;
  double time_s = 0;
  std::optional<ResampleBlendsResult> blends;  // row (2) only
  std::size_t locked = 0;
};

// As a job runs it: remesh projects onto its input, or onto the target surface resample_blends left.
Run run_remesh(const TriangleSoup& in, double L, int iterations) {
  Run r;
  r.mesh = build_mesh(in);
  Context ctx;
  RemeshParams rp;
  rp.target_edge_length = L;
  rp.iterations = iterations;
  const Timer t;
  detect_features(r.mesh, FeaturesParams{});
  remesh(r.mesh, rp, ctx);
  r.time_s = t.elapsed_s();
  return r;
}

Run run_chain(const TriangleSoup& in, double L, int iterations) {
  Run r;
  r.mesh = build_mesh(in);
  Context ctx;
  ResampleBlendsParams p;
  p.size = L;
  if (const char* a = std::getenv("MESHPREP_BENCH_ASPECT")) p.max_aspect_ratio = std::atof(a);  // the trade-off sweep
  RemeshParams rp;
  rp.target_edge_length = L;
  rp.iterations = iterations;
  const Timer t;
  detect_features(r.mesh, FeaturesParams{});
  r.blends = resample_blends(r.mesh, p, ctx);
  r.locked = remesh(r.mesh, rp, ctx).locked_faces;
  r.time_s = t.elapsed_s();
  return r;
}

Run run_cgal(const TriangleSoup& in, double L, int iterations) {
  const peers::CgalRun cg = peers::cgal_isotropic_remesh(in, L, iterations);
  Run r;
  r.time_s = cg.time_s;
  r.mesh = build_mesh(cg.soup);
  return r;
}

// Median profile step over the resampled blends (0 when none).
double median_step(const ResampleBlendsResult& r) {
  std::vector<double> steps;
  for (const BlendReport& b : r.blends)
    if (b.resampled) steps.push_back(b.profile_step_deg);
  if (steps.empty()) return 0;
  std::sort(steps.begin(), steps.end());
  const std::size_t n = steps.size();
  return n % 2 ? steps[n / 2] : 0.5 * (steps[n / 2 - 1] + steps[n / 2]);
}

void print_blends(const ResampleBlendsResult& r) {
  std::printf("    resample_blends: %zu detected, %zu resampled, %zu skipped; faces %zu -> %zu, rim splits %zu; median profile step %.3f deg; "
              "stage two-spike %.4f\n",
              r.blends_detected, r.blends_resampled, r.blends_skipped, r.faces_in, r.faces_out, r.rim_splits, median_step(r),
              r.two_spike_share);
  for (const BlendReport& b : r.blends)
    if (!b.resampled) std::printf("      skipped %s (r %.4g, %zu faces): %s\n", b.kind.c_str(), b.radius, b.faces_in, b.skipped_because.c_str());
}

const char* kRowNames[3] = {"(1) remesh", "(2) resample+remesh", "(3) CGAL isotropic"};

void print_header(bool fillets) {
  std::printf("  %-20s %8s %8s %10s %10s", "row", "faces", "on blend", "blend p95", "blend max");
  if (fillets) std::printf(" %10s %10s", "fillet p95", "fillet max");
  std::printf(" %10s %9s %8s\n", "two-spike", "min ang", "time s");
}

// Row (2)'s figure: blend_jump_figure over the resampled strips (n/a when nothing was resampled).
double strip_share(const Mesh& m) {
  const BlendJumpFigure fig = blend_jump_figure(m, kTolDeg);
  return fig.interior_edges ? fig.share : -1;
}

void print_share(double s) {
  if (s < 0) std::printf(" %10s", "n/a");
  else std::printf(" %10.4f", s);
}

// The three rows of one input at edge length L, with what resample_blends did printed, and the
// median profile step the two-spike figure of rows (1) and (3) compares with.
struct Rows {
  Run runs[3];
  double step = 0;
};
Rows run_rows(const TriangleSoup& in, double L, int iterations) {
  Rows r{{run_remesh(in, L, iterations), run_chain(in, L, iterations), run_cgal(in, L, iterations)}};
  const ResampleBlendsResult& br = *r.runs[1].blends;
  print_blends(br);
  std::printf("    remesh after resample_blends kept %zu locked faces\n", r.runs[1].locked);
  r.step = median_step(br);
  if (br.blends_resampled == 0)
    std::printf("    no blend resampled: row (2) has no strip figure (n/a); rows (1) and (3) count only jumps within 0.25 deg of 0\n");
  return r;
}

// The table of one analytic input.
void bench_analytic(const std::string& name, const TriangleSoup& in, const Exact& surface, double L, int iterations, bool box) {
  std::printf("%s: %zu faces, L = %.4g, %d remesh / CGAL iterations\n", name.c_str(), in.triangle_count(), L, iterations);
  Rows rows = run_rows(in, L, iterations);
  const Run* runs = rows.runs;
  const double step = rows.step;
  print_header(box);
  for (int i = 0; i < 3; ++i) {
    const Mesh& m = runs[i].mesh;
    const Deviation d = curved_deviation(m, surface, 2, 3);
    std::printf("  %-20s %8zu %8zu %10.3f %10.3f", kRowNames[i], count_faces(m), blend_face_count(m, surface), d.p95, d.max);
    if (box) {
      const Deviation fd = curved_deviation(m, surface, 2, 2);
      std::printf(" %10.3f %10.3f", fd.p95, fd.max);
    }
    print_share(i == 1 ? strip_share(m) : two_spike_share(m, fillet_faces(m, surface), step));
    std::printf(" %9.2f %8.3f\n", min_angle_deg(m), runs[i].time_s);
    if (i == 1 && box) {
      const Deviation fl = curved_deviation(m, surface, 2, 2, 1), fu = curved_deviation(m, surface, 2, 2, 0);
      const Deviation cl = curved_deviation(m, surface, 3, 3, 1), cu = curved_deviation(m, surface, 3, 3, 0);
      std::printf("      of (2): fillet samples on locked (f:blend) faces p95 %.3f max %.3f, on the others p95 %.3f max %.3f; "
                  "corner samples locked p95 %.3f max %.3f, others p95 %.3f max %.3f\n",
                  fl.p95, fl.max, fu.p95, fu.max, cl.p95, cl.max, cu.p95, cu.max);
    }
  }
  std::fflush(stdout);
}

// The table of a real part: blend class of the quality report against the input.
void bench_real(const std::string& name, const TriangleSoup& in, double L, int iterations) {
  std::printf("%s: %zu faces, L = %.4g (%.3g of the bbox diagonal), %d remesh / CGAL iterations; blend class = the quality "
              "report's (NormalDeviationReport.blend, 7 samples per face)\n",
              name.c_str(), in.triangle_count(), L, L / bbox_diagonal(build_mesh(in)), iterations);
  const ReferenceSurface ref(in.positions, in.triangles);
  QualityParams qp;
  qp.self_intersections = false;
  const std::vector<RegionClass> classes = quality_detail::reference_face_classes(ref, qp.feature_angle_deg, qp.flat_angle_deg);
  Rows rows = run_rows(in, L, iterations);
  const Run* runs = rows.runs;
  const double step = rows.step;
  std::printf("  %-20s %8s %10s %10s %10s %10s %9s %8s %s\n", "row", "faces", "blend p95", "blend max", "all p95", "two-spike",
              "min ang", "time s", "topology");
  for (int i = 0; i < 3; ++i) {
    const Mesh& m = runs[i].mesh;
    Context ctx;
    const QualityReport q = compute_quality(m, qp, &ref, ctx);
    const NormalDeviationReport& nd = *q.normal_deviation;
    std::printf("  %-20s %8zu %10.3f %10.3f %10.3f", kRowNames[i], count_faces(m), nd.blend.p95_deg, nd.blend.max_deg,
                nd.all.p95_deg);
    print_share(i == 1 ? strip_share(m) : two_spike_share(m, reference_blend_faces(m, ref, classes), step));
    std::printf(" %9.2f %8.3f %s%s\n", q.triangle_quality.min_angle_deg, runs[i].time_s, q.topology.closed ? "closed" : "open",
                q.topology.manifold ? "" : " NON-MANIFOLD");
  }
  std::fflush(stdout);
}

// SPEED: detect_features + resample_blends against two remesh iterations (after detect_features,
// as in the chain) on the same input at the same L.
void bench_speed(const std::string& name, const TriangleSoup& in, double L) {
  std::printf("SPEED %s: %zu faces, L = %.4g\n", name.c_str(), in.triangle_count(), L);
  double features_s = 0;
  FeaturesResult fr;
  ResampleBlendsResult br;
  {
    Mesh m = build_mesh(in);
    ResampleBlendsParams p;
    p.size = L;
    const Timer t;
    fr = detect_features(m, FeaturesParams{});
    features_s = t.elapsed_s();
    br = resample_blends(m, p);
  }
  double remesh_s = 0, remesh_stage_s = 0;
  std::size_t remesh_faces = 0;
  {
    Mesh m = build_mesh(in);
    detect_features(m, FeaturesParams{});
    RemeshParams rp;
    rp.target_edge_length = L;
    rp.iterations = 2;
    rp.untangle_rounds = 0;  // the target is two rounds; the final crossing search is not one
    const Timer t;
    const RemeshResult rr = remesh(m, rp);
    remesh_s = t.elapsed_s();
    remesh_stage_s = rr.time_s;
    remesh_faces = rr.faces_out;
  }
  print_blends(br);
  const double total = features_s + br.time_s;
  std::printf("  detect_features %.3f s + resample_blends %.3f s (blend detection %.3f, resampling %.3f) = %.3f s\n", features_s,
              br.time_s, br.detect_time_s, br.resample_time_s, total);
  std::printf("    (detect_features: curvature %s, %.3f s of it; %zu feature edges)\n", fr.curvature_computed ? "on" : "OFF",
              fr.curvature_time_s, fr.feature_edges);
  std::printf("  remesh, 2 iterations: %.3f s (stage time_s %.3f; %zu faces out)\n", remesh_s, remesh_stage_s, remesh_faces);
  std::printf("  ratio (detect_features + resample_blends) / remesh(2 it) = %.2f (target <= 1); resample_blends alone / remesh(2 it) = "
              "%.2f\n",
              total / remesh_s, br.time_s / remesh_s);
  std::fflush(stdout);
}

double mean_edge(const TriangleSoup& s) { return test::mean_edge_length(s); }

}  // namespace

int main(int argc, char** argv) {
  const int speed_nu = argc > 1 ? std::atoi(argv[1]) : 1448;
  const int iterations = argc > 2 ? std::max(1, std::atoi(argv[2])) : 10;
  const std::string only = argc > 3 ? argv[3] : "";
  auto wanted = [&](const std::string& name) { return only.empty() || name.find(only) != std::string::npos; };
  struct BoxCase { double a, r; int k, m; double L; };
  for (const BoxCase c : {BoxCase{1, 0.2, 8, 16, 0.05}, BoxCase{1, 0.3, 8, 16, 0.03}, BoxCase{1, 0.5, 8, 20, 0.08}}) {
    char name[128];
    std::snprintf(name, sizeof name, "rounded box a %g r %g (k %d, m %d)", c.a, c.r, c.k, c.m);
    if (!wanted(name)) continue;
    bench_analytic(name, test::rounded_box(c.a, c.r, c.k, c.m), rounded_box_surface(c.a), c.L, iterations, true);
  }
  // Torus 4/1: |kmin| <= |kmax| / 3 everywhere, so all of it is one (closed) blend.
  const double major = 4, minor = 1;
  if (wanted("torus 4/1 (256x64)")) {
    const TriangleSoup t = test::torus(major, minor, 256, 64);
    bench_analytic("torus 4/1 (256x64)", t, torus_surface(major), mean_edge(t), iterations, false);
  }
  const std::filesystem::path wheel = std::filesystem::path(MESHPREP_SHARED_MESHES_DIR) / "091_wheel_assembly_part.stl";
  std::optional<TriangleSoup> wheel_soup;
  if (wanted("091_wheel_assembly_part.stl") || wanted("speed")) {
    if (std::filesystem::exists(wheel)) {
      // A CAD export: every row gets the input as `clean` leaves it (the job's first stage).
      Mesh m = build_mesh(io::read_mesh(wheel));
      clean(m, CleanParams{});
      wheel_soup = to_soup(m);
    }
    else std::printf("%s: absent, skipped\n", wheel.c_str());
  }
  const double wheel_L = wheel_soup ? 0.01 * bbox_diagonal(build_mesh(*wheel_soup)) : 0;
  if (wheel_soup && wanted("091_wheel_assembly_part.stl")) bench_real("091_wheel_assembly_part.stl", *wheel_soup, wheel_L, iterations);
  if (speed_nu >= 8 && wanted("speed")) {
    char name[128];
    std::snprintf(name, sizeof name, "torus 4/1 (%dx%d)", speed_nu, speed_nu / 4);
    const TriangleSoup t = test::torus(major, minor, speed_nu, speed_nu / 4);
    bench_speed(name, t, mean_edge(t));
  }
  if (wheel_soup && wanted("speed")) bench_speed("091_wheel_assembly_part.stl", *wheel_soup, wheel_L);
  return 0;
}
