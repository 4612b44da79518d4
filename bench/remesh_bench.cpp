// Remeshing side by side: meshprep's remesh stage and CGAL's
// Polygon_mesh_processing::isotropic_remeshing (5.5; detect_sharp_edges at the same 30° feeding
// edge_is_constrained_map, same target edge length and iteration count). Same input soup for both;
// every output is judged by the same quality report against a reference surface of the input.
// Inputs: a torus made in code (~1M faces by default), the shared CAD parts (fandisk, the wheel
// part, abc3, abc8, block, flange, joint, rocker-arm) at 1% and 0.5% of the diagonal, judged
// against the file as read (self-intersecting pairs beside the input's), and an aliased box
// (marching tetrahedra, chamfered edges; there also the area share whose normal is more than 5°
// off the exact box normals).
// Usage: remesh_bench [torus_nu=1000 (torus of nu x nu/2 quads)] [iterations=5] [skip_cgal=0 (1: not on the torus, 2: nowhere)]
//                     [only=(all): run only the inputs whose name contains this, e.g. wheel]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "bench/cgal_remesh.h"
#include "io/mesh_io.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/quality.h"
#include "pipeline/remesh.h"
#include "tests/support/remesh_shapes.h"
#include "tests/support/shapes.h"

using namespace meshprep;

namespace {


double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Row {
  std::string tool;
  double time_s = 0, per_iteration_s = 0;
  std::size_t faces = 0;
  double min_angle_deg = 0, normal_p95_deg = 0, hausdorff_rel = 0, valence6 = 0, off_axis_5deg = -1;
  std::size_t degenerate = 0;
  long long pairs = -1;  // self-intersecting face pairs (-1 = not searched)
  bool closed = false, manifold = false;
};

// Area share of faces whose normal is more than 5° from the nearest axis direction (box only).
double off_axis_share(const Mesh& m) {
  double off = 0, total = 0;
  for (auto f : m.faces()) {
    Vec3 q[3];
    int k = 0;
    for (auto v : m.fv_range(f)) q[k++] = m.point(v);
    const Vec3 n = geom::triangle_normal(q[0], q[1], q[2]);
    const double a = geom::triangle_area(q[0], q[1], q[2]);
    const double c = std::max({std::abs(n[0]), std::abs(n[1]), std::abs(n[2])});
    total += a;
    if (c < std::cos(geom::deg_to_rad(5))) off += a;
  }
  return total > 0 ? off / total : 0;
}

Row judge(const std::string& tool, double t, int iterations, const Mesh& m, const ReferenceSurface& ref, bool box) {
  Context ctx;
  QualityParams qp;
  qp.self_intersections = !box && m.n_faces() < 2000000;
  const QualityReport q = compute_quality(m, qp, &ref, ctx);
  Row r;
  r.tool = tool;
  r.time_s = t;
  r.per_iteration_s = t / iterations;
  r.faces = m.n_faces();
  r.min_angle_deg = q.triangle_quality.min_angle_deg;
  r.normal_p95_deg = q.normal_deviation->all.p95_deg;
  r.hausdorff_rel = q.distance->hausdorff_rel;
  r.valence6 = q.valence.valence6_share;
  r.degenerate = q.triangle_quality.degenerate_faces;
  r.closed = q.topology.closed;
  r.manifold = q.topology.manifold;
  if (q.topology.self_intersections_checked) r.pairs = static_cast<long long>(q.topology.self_intersecting_pairs);
  if (box) r.off_axis_5deg = off_axis_share(m);
  return r;
}

Row run_meshprep(const TriangleSoup& in, double L, int iterations, const ReferenceSurface& ref, bool box) {
  static const auto logger = std::getenv("MESHPREP_BENCH_LOG") ? spdlog::stderr_color_mt("remesh") : nullptr;
  Context ctx(logger);
  Mesh m = build_mesh(in);
  RemeshParams p;
  p.target_edge_length = L;
  p.iterations = iterations;
  p.recover_features = box;  // the aliased box; CAD chamfers are shape (off by default)
  const double t0 = now_s();
  const RemeshResult res = remesh(m, p, ctx);
  const double t = now_s() - t0;
  std::printf("    meshprep phases: setup %.2f recover %.2f split %.2f collapse %.2f flip %.2f relax %.2f polish %.2f "
              "untangle %.2f, stats and distance %.2f s; recovered %zu%s\n",
              res.setup_time_s, res.recover_time_s, res.split_time_s, res.collapse_time_s, res.flip_time_s,
              res.relax_time_s, res.polish_time_s, res.untangle_time_s,
              res.time_s - res.setup_time_s - res.recover_time_s - res.split_time_s - res.collapse_time_s -
                  res.flip_time_s - res.relax_time_s - res.polish_time_s - res.untangle_time_s,
              res.recovered_feature_vertices, res.recovery_rejected ? " (rejected)" : "");
  return judge("meshprep", t, iterations, m, ref, box);
}

Row run_cgal(const TriangleSoup& in, double L, int iterations, const ReferenceSurface& ref, bool box) {
  const peers::CgalRun cg = peers::cgal_isotropic_remesh(in, L, iterations);
  return judge("CGAL", cg.time_s, iterations, build_mesh(cg.soup), ref, box);
}

void print(const Row& r) {
  std::printf("  %-9s %8.3f s (%7.3f s/it) %8zu faces  min angle %6.2f  ndev p95 %6.2f deg  hausdorff %.2e  val6 %.3f  "
              "degenerate %zu  %s%s",
              r.tool.c_str(), r.time_s, r.per_iteration_s, r.faces, r.min_angle_deg, r.normal_p95_deg, r.hausdorff_rel,
              r.valence6, r.degenerate, r.closed ? "closed" : "open", r.manifold ? "" : " NON-MANIFOLD");
  if (r.pairs >= 0) std::printf("  crossing pairs %lld", r.pairs);
  if (r.off_axis_5deg >= 0) std::printf("  area >5deg off box normals %.3f%%", 100 * r.off_axis_5deg);
  std::printf("\n");
}

void bench(const std::string& name, const TriangleSoup& in, double L, int iterations, bool cgal, bool box = false) {
  std::printf("%s: %zu faces, L = %.4g, %d iterations (distances relative to the bbox diagonal)\n", name.c_str(),
              in.triangle_count(), L, iterations);
  const ReferenceSurface ref(in.positions, in.triangles);
  if (!box) {
    Context ctx;
    const QualityReport q = compute_quality(build_mesh(in), QualityParams{}, nullptr, ctx);
    std::printf("  input: min angle %.2f, crossing pairs %zu\n", q.triangle_quality.min_angle_deg, q.topology.self_intersecting_pairs);
  }
  const Row mp = run_meshprep(in, L, iterations, ref, box);
  print(mp);
  if (!cgal) std::printf("  per 1M output faces: meshprep %.3f s/it\n", mp.per_iteration_s * 1e6 / double(mp.faces));
  if (cgal) {
    const Row cg = run_cgal(in, L, iterations, ref, box);
    print(cg);
    std::printf("  ratio CGAL/meshprep time: %.2f; per 1M output faces: meshprep %.3f s/it, CGAL %.3f s/it\n",
                cg.time_s / mp.time_s, mp.per_iteration_s * 1e6 / double(mp.faces), cg.per_iteration_s * 1e6 / double(cg.faces));
  }
  std::fflush(stdout);
}

double mean_edge(const TriangleSoup& s) { return test::mean_edge_length(s); }

double diagonal(const TriangleSoup& s) { return bbox_diagonal(build_mesh(s)); }

}  // namespace

int main(int argc, char** argv) {
  const int torus_nu = argc > 1 ? std::max(8, std::atoi(argv[1])) : 1000;
  const int iterations = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const int skip_cgal = argc > 3 ? std::atoi(argv[3]) : 0;
  const bool cgal_torus = skip_cgal == 0, cgal_others = skip_cgal < 2;
  const std::string only = argc > 4 ? argv[4] : "";
  auto wanted = [&](const std::string& name) { return only.empty() || name.find(only) != std::string::npos; };
  if (wanted("torus")) {
    const TriangleSoup torus = test::torus(3, 1, torus_nu, torus_nu / 2);
    bench("torus (generated)", torus, mean_edge(torus), iterations, cgal_torus);
  }
  if (wanted("box")) {
    const TriangleSoup box = test::aliased_box(0, 1, 48, 0.37);
    bench("aliased box (marching tetrahedra, 48^3 cells)", box, 0.02, iterations, cgal_others, true);
  }
  const std::filesystem::path dir(MESHPREP_SHARED_MESHES_DIR);
  for (const char* name : {"fandisk.off", "091_wheel_assembly_part.stl", "abc3.stl", "abc8.stl", "block.off", "flange.stl.gz",
                           "joint.off", "rocker-arm.off"}) {
    if (!wanted(name)) continue;
    const std::filesystem::path path = dir / name;
    if (!std::filesystem::exists(path)) {
      std::printf("%s: absent, skipped\n", path.c_str());
      continue;
    }
    const TriangleSoup s = io::read_mesh(path);
    for (double rel : {0.01, 0.005}) bench(std::string(name) + " at " + std::to_string(rel), s, rel * diagonal(s), iterations, cgal_others);
  }
  return 0;
}
