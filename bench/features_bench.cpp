// Feature detection and curvature on a ~1M-face mesh, meshprep next to the peers in the same run:
//  - dihedral pass: meshprep's flat parallel edge classification (face normals precomputed once)
//    vs OpenMesh's own per-edge loop (`mesh.calc_dihedral_angle(e)` over all edges);
//  - curvature: meshprep's compute_curvature (flat, parallel; also on one thread, the per-core
//    rate, which other load on the machine distorts less) vs a plain per-vertex implementation
//    of the same fit written the usual OpenMesh way (circulators, a std::set neighbourhood and an
//    Eigen dynamic least-squares solve per vertex, serial).
// Best of N runs each. Usage: features_bench [faces_millions=1] [runs=5]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <set>
#include <vector>

#include <time.h>

#include <Eigen/Dense>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "tests/support/curvature_reference.h"
#include "tests/support/shapes.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/curvature.h"
#include "pipeline/features.h"
#include "pipeline/features/detail.h"

using namespace meshprep;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Process CPU seconds of the fastest run of the last best_of call: on a loaded machine,
// n / (cpu / threads) estimates the rate on dedicated cores (assumes the loop scales).
double g_best_cpu = 0;

// `before` runs untimed ahead of every run.
template <class Fn, class Before = void (*)()>
double best_of(int runs, Fn&& fn, Before&& before = [] {}) {
  double best = 1e300;
  for (int i = 0; i < runs; ++i) {
    before();
    const double t = now_s(), c = cpu_s();
    fn();
    const double wall = now_s() - t;
    if (wall < best) {
      best = wall;
      g_best_cpu = cpu_s() - c;
    }
  }
  return best;
}

int g_threads = 1;
// `threads`: cores the loop can use (1 for the serial peers).
void row(const char* name, double wall, std::size_t n, const char* unit, int threads) {
  std::printf("  %-46s %9.2f ms  %8.2f M %s/s   (cpu-time estimate on %d free core%s: %8.2f M/s)\n", name,
              1e3 * wall, static_cast<double>(n) / wall / 1e6, unit, threads, threads > 1 ? "s" : "",
              static_cast<double>(n) / (g_best_cpu / threads) / 1e6);
}

// The plain way: per vertex a std::set 2-ring by circulators, OpenMesh's vertex normal and a
// dynamic-size Eigen least-squares solve of the same 5-unknown paraboloid (test::plain_paraboloid_fit).
double plain_curvature(Mesh& mesh, std::vector<double>& kmax) {
  kmax.assign(mesh.n_vertices(), 0);
  double checksum = 0;
  for (auto v : mesh.vertices()) {
    Mesh::Normal n;
    mesh.calc_vertex_normal_correct(v, n);
    n.normalize();
    const test::PlainFit c = test::plain_paraboloid_fit(mesh, v, n);
    const double mean = c.a + c.c, disc = std::sqrt((c.a - c.c) * (c.a - c.c) + c.b * c.b);
    kmax[static_cast<std::size_t>(v.idx())] = std::abs(mean + disc) >= std::abs(mean - disc) ? mean + disc : mean - disc;
    checksum += kmax[static_cast<std::size_t>(v.idx())];
  }
  return checksum;
}

}  // namespace

int main(int argc, char** argv) {
  const double millions = argc > 1 ? std::atof(argv[1]) : 1.0;
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const int nv_ring = 500;
  const int nu = std::max(3, static_cast<int>(millions * 1e6 / (2.0 * nv_ring)));
  Mesh mesh = build_mesh(meshprep::test::torus(3, 1, nu, nv_ring));  // crease-free, curved
  const std::size_t ne = mesh.n_edges(), nvert = mesh.n_vertices();
  g_threads = tbb::info::default_concurrency();
  double load[1] = {0};
  getloadavg(load, 1);
  std::printf("load average %.1f (other processes share the cores; wall rates are lower bounds)\n", load[0]);
  std::printf("torus: %zu faces, %zu edges, %zu vertices; %d threads; best of %d runs\n", mesh.n_faces(), ne,
              nvert, tbb::info::default_concurrency(), runs);

  // --- dihedral pass ---
  std::vector<Vec3> normals;
  std::vector<double> areas;
  const double t_normals = best_of(runs, [&] { compute_face_geometry(mesh, normals, areas); });
  const double cpu_normals = g_best_cpu;
  std::size_t ours_count = 0;
  const double t_edges = best_of(runs, [&] {
    const auto kind = features_detail::classify_edges(mesh, normals, nullptr, 0.5, 180.0);
    ours_count = static_cast<std::size_t>(std::count(kind.begin(), kind.end(), features_detail::kDihedral));
  });
  const double cpu_edges = g_best_cpu;
  std::size_t peer_count = 0;
  const double threshold_rad = 0.5 * std::numbers::pi / 180;
  const double t_peer = best_of(std::min(runs, 3), [&] {
    peer_count = 0;
    for (auto e : mesh.edges()) peer_count += std::abs(mesh.calc_dihedral_angle(e)) > threshold_rad;
  });
  const double cpu_peer = g_best_cpu;
  std::printf("\ndihedral pass (threshold 0.5 deg; %zu vs %zu feature edges)\n", ours_count, peer_count);
  g_best_cpu = cpu_edges;
  row("meshprep edge loop (normals precomputed)", t_edges, ne, "edges", g_threads);
  g_best_cpu = cpu_normals + cpu_edges;
  row("meshprep face normals + edge loop", t_normals + t_edges, ne, "edges", g_threads);
  g_best_cpu = cpu_peer;
  row("OpenMesh calc_dihedral_angle loop (serial)", t_peer, ne, "edges", 1);
  std::printf("  ratio (wall): %.1fx (edge loop), %.1fx (normals + edge loop)\n", t_peer / t_edges,
              t_peer / (t_normals + t_edges));

  // --- curvature ---
  const std::vector<std::uint8_t> no_features(ne, 0);
  // The previous run's field is released before each timed run (as in a job, where one field
  // lives at a time; assigning over it would time its release and keep two fields' memory).
  // One untimed call first: the process's first calls also pay the allocator's growth (glibc
  // raises its mmap and trim thresholds after the first large frees), whichever variant runs first.
  CurvatureField field = compute_curvature(mesh, normals, areas, no_features, 2);
  const auto release = [&] { field = CurvatureField{}; };
  const double t_c1 = best_of(runs, [&] { field = compute_curvature(mesh, normals, areas, no_features, 1); }, release);
  const double cpu_c1 = g_best_cpu;
  double t_c2_serial = 0, cpu_c2_serial = 0;
  {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    t_c2_serial = best_of(runs, [&] { field = compute_curvature(mesh, normals, areas, no_features, 2); }, release);
    cpu_c2_serial = g_best_cpu;
  }
  const double t_c2 = best_of(runs, [&] { field = compute_curvature(mesh, normals, areas, no_features, 2); }, release);
  const double cpu_c2 = g_best_cpu;
  // The same with every large buffer on fresh memory (no retained mappings, huge_buffer.h): the
  // first call of a process, when no earlier stage freed buffers of that size.
  const std::size_t retention = buffer_retention().limit_bytes;
  set_buffer_retention_limit(0);
  const double t_c2_fresh = best_of(runs, [&] { field = compute_curvature(mesh, normals, areas, no_features, 2); }, release);
  const double cpu_c2_fresh = g_best_cpu;
  set_buffer_retention_limit(retention);
  std::vector<double> plain_kmax;
  double checksum = 0;
  const double t_plain = best_of(1, [&] { checksum = plain_curvature(mesh, plain_kmax); });
  const double cpu_plain = g_best_cpu;
  double max_diff = 0;
  for (std::size_t i = 0; i < nvert; ++i) max_diff = std::max(max_diff, std::abs(plain_kmax[i] - field.kmax[i]));
  std::printf("\ncurvature (plain checksum %.6g; max |kmax difference| to meshprep 2-ring %.2e)\n", checksum, max_diff);
  g_best_cpu = cpu_c1;
  row("meshprep compute_curvature, 1 ring", t_c1, nvert, "vertices", g_threads);
  g_best_cpu = cpu_c2;
  row("meshprep compute_curvature, 2 rings (default)", t_c2, nvert, "vertices", g_threads);
  g_best_cpu = cpu_c2_fresh;
  row("  the same on fresh memory (no retained buffers)", t_c2_fresh, nvert, "vertices", g_threads);
  g_best_cpu = cpu_c2_serial;
  row("meshprep compute_curvature, 2 rings, 1 thread", t_c2_serial, nvert, "vertices", 1);
  g_best_cpu = cpu_plain;
  row("plain per-vertex OpenMesh + Eigen, 2 rings (serial)", t_plain, nvert, "vertices", 1);
  std::printf("  ratio (wall): %.1fx (2 rings)\n", t_plain / t_c2);

  // --- whole stage ---
  FeaturesParams p;
  Context ctx;
  FeaturesResult r;
  const double t_stage = best_of(runs, [&] { r = detect_features(mesh, p, ctx); });
  std::printf("\ndetect_features (defaults): %.2f ms (dihedral %.2f, lines %.2f, curvature %.2f ms)\n", 1e3 * t_stage,
              1e3 * r.dihedral_time_s, 1e3 * r.lines_time_s, 1e3 * r.curvature_time_s);
  p.robust = true;
  const double t_robust = best_of(std::min(runs, 2), [&] { r = detect_features(mesh, p, ctx); });
  std::printf("detect_features (robust):   %.2f ms (normal filter %.2f ms)\n", 1e3 * t_robust, 1e3 * r.filter_time_s);
  return 0;
}
