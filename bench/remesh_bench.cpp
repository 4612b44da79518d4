// Remeshing side by side: meshprep's remesh stage and CGAL's
// Polygon_mesh_processing::isotropic_remeshing (5.5; detect_sharp_edges at the same 30° feeding
// edge_is_constrained_map, same target edge length and iteration count). Same input soup for both;
// every output is judged by the same quality report against a reference surface of the input.
// Inputs: a torus made in code (~1M faces by default), fandisk and 091_wheel_assembly_part
// (shared meshes), and an aliased box (marching tetrahedra, chamfered edges; there also the area
// share whose normal is more than 5° off the exact box normals).
// Usage: remesh_bench [torus_nu=1000 (torus of nu x nu/2 quads)] [iterations=5] [skip_cgal=0 (1: not on the torus, 2: nowhere)]
//                     [only=(all): run only the inputs whose name contains this, e.g. wheel]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>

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

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Row {
  std::string tool;
  double time_s = 0, per_iteration_s = 0;
  std::size_t faces = 0;
  double min_angle_deg = 0, normal_p95_deg = 0, hausdorff_rel = 0, valence6 = 0, off_axis_5deg = -1;
  std::size_t degenerate = 0;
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
  qp.self_intersections = false;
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
  const double t0 = now_s();
  const RemeshResult res = remesh(m, p, ctx);
  const double t = now_s() - t0;
  std::printf("    meshprep phases: setup %.2f recover %.2f split %.2f collapse %.2f flip %.2f relax %.2f polish %.2f, "
              "stats and distance %.2f s; recovered %zu%s\n",
              res.setup_time_s, res.recover_time_s, res.split_time_s, res.collapse_time_s, res.flip_time_s,
              res.relax_time_s, res.polish_time_s,
              res.time_s - res.setup_time_s - res.recover_time_s - res.split_time_s - res.collapse_time_s -
                  res.flip_time_s - res.relax_time_s - res.polish_time_s,
              res.recovered_feature_vertices, res.recovery_rejected ? " (rejected)" : "");
  return judge("meshprep", t, iterations, m, ref, box);
}

Row run_cgal(const TriangleSoup& in, double L, int iterations, const ReferenceSurface& ref, bool box) {
  CgalMesh cm;
  std::vector<CgalMesh::Vertex_index> vh;
  vh.reserve(in.vertex_count());
  for (std::size_t v = 0; v < in.vertex_count(); ++v)
    vh.push_back(cm.add_vertex(Kernel::Point_3(in.positions[3 * v], in.positions[3 * v + 1], in.positions[3 * v + 2])));
  for (std::size_t t = 0; t < in.triangle_count(); ++t)
    cm.add_face(vh[in.triangles[3 * t]], vh[in.triangles[3 * t + 1]], vh[in.triangles[3 * t + 2]]);
  const double t0 = now_s();
  auto eif = cm.add_property_map<CgalMesh::Edge_index, bool>("e:is_feature", false).first;
  PMP::detect_sharp_edges(cm, 30.0, eif);
  PMP::isotropic_remeshing(faces(cm), L, cm, CGAL::parameters::number_of_iterations(iterations).edge_is_constrained_map(eif));
  const double t = now_s() - t0;
  cm.collect_garbage();
  TriangleSoup s;
  for (auto v : cm.vertices()) {
    const auto& p = cm.point(v);
    s.positions.insert(s.positions.end(), {p.x(), p.y(), p.z()});
  }
  for (auto f : cm.faces())
    for (auto v : CGAL::vertices_around_face(cm.halfedge(f), cm)) s.triangles.push_back(std::uint32_t(v.idx()));
  return judge("CGAL", t, iterations, build_mesh(s), ref, box);
}

void print(const Row& r) {
  std::printf("  %-9s %8.3f s (%7.3f s/it) %8zu faces  min angle %6.2f  ndev p95 %6.2f deg  hausdorff %.2e  val6 %.3f  "
              "degenerate %zu  %s%s",
              r.tool.c_str(), r.time_s, r.per_iteration_s, r.faces, r.min_angle_deg, r.normal_p95_deg, r.hausdorff_rel,
              r.valence6, r.degenerate, r.closed ? "closed" : "open", r.manifold ? "" : " NON-MANIFOLD");
  if (r.off_axis_5deg >= 0) std::printf("  area >5deg off box normals %.3f%%", 100 * r.off_axis_5deg);
  std::printf("\n");
}

void bench(const std::string& name, const TriangleSoup& in, double L, int iterations, bool cgal, bool box = false) {
  std::printf("%s: %zu faces, L = %.4g, %d iterations (distances relative to the bbox diagonal)\n", name.c_str(),
              in.triangle_count(), L, iterations);
  const ReferenceSurface ref(in.positions, in.triangles);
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

// Mean edge length of a soup (each triangle's three edges; interior edges count twice, which
// does not change the mean).
double mean_edge(const TriangleSoup& s) {
  double sum = 0;
  for (std::size_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto a = s.vertex(s.triangles[3 * t + k]), b = s.vertex(s.triangles[3 * t + (k + 1) % 3]);
      sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
  return sum / double(3 * s.triangle_count());
}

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
  for (const char* name : {"fandisk.off", "091_wheel_assembly_part.stl"}) {
    if (!wanted(name)) continue;
    const std::filesystem::path path = dir / name;
    if (!std::filesystem::exists(path)) {
      std::printf("%s: absent, skipped\n", path.c_str());
      continue;
    }
    const TriangleSoup s = io::read_mesh(path);
    bench(name, s, 0.01 * diagonal(s), iterations, cgal_others);
  }
  return 0;
}
