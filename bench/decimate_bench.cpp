// Decimation to 10% side by side: meshprep's decimate stage, meshoptimizer's meshopt_simplify
// (0.18; target_error 1e-2, border not locked) and OpenMesh's Decimater (ModQuadric +
// ModNormalFlipping, on an OpenMesh TriMesh of its own float type). Same input soup for all;
// every output is judged by the same quality report against a reference surface of the input.
// Inputs: a ~1M-face torus made in code, fandisk (shared meshes) 1:4-split to ~830k faces, and
// shared CAD parts as exported (the Ahmed body, a wheel part, rocker-arm, ...). Besides distances
// and normals: flipped and degenerate faces, and fins (interior edges whose faces meet at more
// than 150°; the generated inputs have none, the wheel part 114 and block 65 as exported).
// Usage: decimate_bench [ratio=0.1] [skip_openmesh=0] [torus_nu=1000 (torus of nu x nu/2 quads)]
//        [skip_shared=0 (fandisk and the CAD parts)] [runs=3]. For instruction counts under load:
//        valgrind --tool=callgrind --toggle-collect='meshprep::decimate(*'
//        --toggle-collect=meshopt_simplify ... 0.1 1 300 1
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "io/mesh_io.h"
#include "tests/support/shapes.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/decimate.h"
#include "pipeline/quality.h"

using namespace meshprep;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One 1:4 midpoint split (keeps the geometry and its sharp edges exactly).
TriangleSoup split4(const TriangleSoup& in) {
  TriangleSoup s;
  s.positions = in.positions;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto [it, fresh] = mid.try_emplace({key.first, key.second}, std::uint32_t(s.positions.size() / 3));
    if (fresh)
      for (int k = 0; k < 3; ++k) s.positions.push_back(0.5 * (in.positions[3 * a + k] + in.positions[3 * b + k]));
    return it->second;
  };
  for (std::size_t t = 0; t < in.triangle_count(); ++t) {
    const std::uint32_t a = in.triangles[3 * t], b = in.triangles[3 * t + 1], c = in.triangles[3 * t + 2];
    const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    s.triangles.insert(s.triangles.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
  }
  return s;
}

struct Row {
  std::string tool;
  double time_s = 0;
  std::size_t faces = 0;
  double hausdorff_rel = 0, rms_rel = 0, normal_p95_deg = 0, min_angle_deg = 0;
  std::size_t flipped = 0, degenerate = 0;
  std::size_t fins = 0;  // interior edges whose faces meet at a dihedral angle above 150°
};

std::size_t fin_edges(Mesh& m) {
  m.request_face_normals();
  m.update_face_normals();
  std::size_t n = 0;
  for (auto e : m.edges()) n += !m.is_boundary(e) && std::abs(m.calc_dihedral_angle(e)) > 150 * std::numbers::pi / 180;
  return n;
}

// Faces whose normal opposes the reference normal at the closest point of their centroid.
std::size_t flipped_faces(const Mesh& m, const ReferenceSurface& ref) {
  std::size_t n = 0;
  for (auto f : m.faces()) {
    Vec3 q[3];
    int k = 0;
    for (auto v : m.fv_range(f)) q[k++] = m.point(v);
    const Vec3 nrm = geom::triangle_normal(q[0], q[1], q[2]);
    ReferenceSurface::QueryOptions o;
    o.preferred_normal = &nrm;
    const ClosestPoint cp = ref.closest_point((q[0] + q[1] + q[2]) / 3.0, o);
    n += cp.found && OpenMesh::dot(cp.normal, nrm) < 0;
  }
  return n;
}

Row judge(const std::string& tool, double t, const TriangleSoup& out, const ReferenceSurface& ref) {
  Context ctx;
  Mesh m = build_mesh(out);
  QualityParams qp;
  qp.self_intersections = false;
  const QualityReport q = compute_quality(m, qp, &ref, ctx);
  Row r;
  r.tool = tool;
  r.time_s = t;
  r.faces = m.n_faces();
  r.hausdorff_rel = q.distance->hausdorff_rel;
  r.rms_rel = q.distance->rms_rel;
  r.normal_p95_deg = q.normal_deviation->all.p95_deg;
  r.min_angle_deg = q.triangle_quality.min_angle_deg;
  r.degenerate = q.triangle_quality.degenerate_faces;
  r.flipped = flipped_faces(m, ref);
  r.fins = fin_edges(m);
  return r;
}

// One timed run: the output soup and the seconds.
struct Run {
  TriangleSoup out;
  double time_s = 0;
};

Run run_meshprep(const TriangleSoup& in, double ratio) {
  static const auto logger = std::getenv("MESHPREP_BENCH_LOG") ? spdlog::stderr_color_mt("decimate") : nullptr;
  Context ctx(logger);
  Mesh m = build_mesh(in);
  DecimateParams p;
  p.target_ratio = ratio;
  const double t0 = now_s();
  decimate(m, p, ctx);
  const double t = now_s() - t0;
  return {to_soup(m), t};
}

Run run_meshopt(const TriangleSoup& in, double ratio) {
  std::vector<float> pos(in.positions.begin(), in.positions.end());
  std::vector<unsigned> out(in.triangles.size());
  const std::size_t target = 3 * std::size_t(std::llround(ratio * double(in.triangle_count())));
  float err = 0;
  const double t0 = now_s();
  const std::size_t n = meshopt_simplify(out.data(), in.triangles.data(), in.triangles.size(), pos.data(),
                                         in.vertex_count(), 12, target, 1e-2f, 0, &err);
  const double t = now_s() - t0;
  Run r;
  r.out.positions = in.positions;
  r.out.triangles.assign(out.begin(), out.begin() + long(n));
  r.time_s = t;
  return r;
}

// The best time of `runs` interleaved runs of each (both outputs are the same every run): the
// first run in a process pays the first-touch page faults of its arrays, which on this kind of
// virtual machine cost ~3 ms per MB of 4 KiB pages, whichever tool runs first.
std::pair<Row, Row> best_of(const TriangleSoup& in, double ratio, int runs, const ReferenceSurface& ref) {
  Run mp, mo;
  for (int r = 0; r < runs; ++r) {
    Run a = run_meshprep(in, ratio), b = run_meshopt(in, ratio);
    if (r == 0 || a.time_s < mp.time_s) mp = std::move(a);
    if (r == 0 || b.time_s < mo.time_s) mo = std::move(b);
  }
  return {judge("meshprep", mp.time_s, mp.out, ref), judge("meshopt", mo.time_s, mo.out, ref)};
}

struct OmTraits : OpenMesh::DefaultTraits {
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;

Row run_openmesh(const TriangleSoup& in, double ratio, const ReferenceSurface& ref) {
  OmMesh m;
  std::vector<OmMesh::VertexHandle> vh;
  for (std::size_t v = 0; v < in.vertex_count(); ++v)
    vh.push_back(m.add_vertex(OmMesh::Point(float(in.positions[3 * v]), float(in.positions[3 * v + 1]),
                                            float(in.positions[3 * v + 2]))));
  for (std::size_t t = 0; t < in.triangle_count(); ++t)
    m.add_face(vh[in.triangles[3 * t]], vh[in.triangles[3 * t + 1]], vh[in.triangles[3 * t + 2]]);
  m.update_face_normals();
  const double t0 = now_s();
  OpenMesh::Decimater::DecimaterT<OmMesh> dec(m);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  dec.add(quadric);
  dec.add(flipping);
  dec.module(quadric).unset_max_err();
  dec.initialize();
  dec.decimate_to_faces(0, std::size_t(std::llround(ratio * double(in.triangle_count()))));
  m.garbage_collection();
  const double t = now_s() - t0;
  TriangleSoup s;
  for (auto v : m.vertices()) s.positions.insert(s.positions.end(), {m.point(v)[0], m.point(v)[1], m.point(v)[2]});
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) s.triangles.push_back(std::uint32_t(v.idx()));
  return judge("OpenMesh", t, s, ref);
}

void print(const Row& r) {
  std::printf("  %-9s %8.3f s %8zu faces  hausdorff %.2e  rms %.2e  ndev p95 %6.2f deg  min angle %6.2f deg  flipped %zu  degenerate %zu  fins %zu\n",
              r.tool.c_str(), r.time_s, r.faces, r.hausdorff_rel, r.rms_rel, r.normal_p95_deg, r.min_angle_deg, r.flipped,
              r.degenerate, r.fins);
}

void bench(const std::string& name, const TriangleSoup& in, double ratio, bool openmesh, int runs) {
  std::printf("%s: %zu faces -> %.0f%% (distances relative to the bbox diagonal; meshprep and meshopt: best of %d "
              "interleaved runs, OpenMesh: one run)\n",
              name.c_str(), in.triangle_count(), 100 * ratio, runs);
  const ReferenceSurface ref(in.positions, in.triangles);
  Mesh input = build_mesh(in);
  std::printf("  input: %zu fins\n", fin_edges(input));
  const auto [mp, mo] = best_of(in, ratio, runs, ref);
  print(mp);
  print(mo);
  std::printf("  ratio meshprep/meshopt time: %.2f\n", mp.time_s / mo.time_s);
  if (openmesh) {
    const Row om = run_openmesh(in, ratio, ref);
    print(om);
    std::printf("  ratio OpenMesh/meshprep time: %.1f\n", om.time_s / mp.time_s);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const double ratio = argc > 1 ? std::atof(argv[1]) : 0.1;
  const bool openmesh = !(argc > 2 && std::atoi(argv[2]) != 0);
  const int torus_nu = argc > 3 ? std::max(4, std::atoi(argv[3])) : 1000;
  const bool with_shared = !(argc > 4 && std::atoi(argv[4]) != 0);
  const int runs = argc > 5 ? std::max(1, std::atoi(argv[5])) : 3;
  bench("torus (generated)", meshprep::test::torus(3, 1, torus_nu, torus_nu / 2), ratio, openmesh, runs);
  const std::filesystem::path fandisk = std::filesystem::path(MESHPREP_SHARED_MESHES_DIR) / "fandisk.off";
  if (!with_shared) return 0;
  if (std::filesystem::exists(fandisk)) {
    TriangleSoup base = io::read_mesh(fandisk);
    weld_exact(base);
    bench("fandisk x64 (1:4 split three times)", split4(split4(split4(base))), ratio, openmesh, runs);
  } else {
    std::printf("fandisk: %s absent, skipped\n", fandisk.c_str());
  }
  // Real CAD exports as they come (small, so their times are noise): what each tool does to a
  // coarse tessellation with slivers, fillets and spurious short feature lines. The Ahmed body is
  // the CFD reference shape (flat sides, 90° edges, the 25° slant).
  for (const char* part : {"ahmed_body.stl", "091_wheel_assembly_part.stl", "rocker-arm.off", "abc3.stl", "block.off",
                           "flange.stl.gz", "abc8.stl"}) {
    const std::filesystem::path path = std::filesystem::path(MESHPREP_SHARED_MESHES_DIR) / part;
    if (!std::filesystem::exists(path)) continue;
    bench(std::string(part) + " (CAD export)", io::read_mesh(path), ratio, openmesh, runs);
  }
  return 0;
}
