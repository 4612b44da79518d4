// wrap (mesh_dexels + Extended Marching Cubes) side by side with OpenVDB's
// tools::meshToLevelSet + tools::volumeToMesh at the same voxel size on the same inputs. Each
// run is a forked child, so time and peak memory (VmHWM minus the RSS at the fork) are its own.
// Quality: area-weighted normal deviation of the output faces from the input face at the
// closest point (sampled), share of area off by more than 10 degrees, closed + manifold.
//   isosurface_bench [output_dir]   (output_dir: write our wraps as STL for surfaceCheck)
#include "io/mesh_io.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/extract/mesh_dexel.h"
#include "pipeline/wrap.h"
#include "tests/support/shapes.h"
#include "tests/support/surface_checks.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

using namespace meshprep;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

long status_kb(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
  return 0;
}

struct Run {
  double t1 = 0, t2 = 0;       // phase times: ours dexels / extract; OpenVDB level set / mesh
  double peak_mb = 0;          // VmHWM - RSS at start
  double faces = 0;
  double closed_manifold = 0;  // 1 / 0
  double mean_dev_deg = 0, off10_share = 0;
  double features = 0;         // ours: feature points
};

void quality(const TriangleSoup& out, const ReferenceSurface& ref, Run& r) {
  const Mesh m = build_mesh(out);
  const auto c = test::check_surface(m);
  r.faces = double(out.triangle_count());
  r.closed_manifold = c.closed_manifold() && c.faces == out.triangle_count() ? 1 : 0;
  const std::size_t n = out.triangle_count();
  const std::size_t step = std::max<std::size_t>(1, n / 200000);
  double area_sum = 0, dev_sum = 0, off = 0;
  for (std::size_t t = 0; t < n; t += step) {
    const auto* v = &out.triangles[3 * t];
    const Vec3 a(&out.positions[3 * v[0]]), b(&out.positions[3 * v[1]]), cc(&out.positions[3 * v[2]]);
    Vec3 nn = (b - a) % (cc - a);
    const double area = 0.5 * nn.norm();
    if (!(area > 0)) continue;
    nn /= 2 * area;
    const ClosestPoint cp = ref.closest_point((a + b + cc) / 3);
    if (!cp.found) continue;
    // Orientation-free: OpenVDB's winding differs from ours.
    const double dev = std::acos(std::min(1.0, std::abs(nn | cp.normal))) * 180 / M_PI;
    area_sum += area, dev_sum += area * dev;
    if (dev > 10) off += area;
  }
  r.mean_dev_deg = dev_sum / area_sum;
  r.off10_share = off / area_sum;
}

template <class Fn>
Run in_child(Fn&& fn) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  std::fflush(stdout);  // or the child repeats the buffered lines
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    Run r;
    const long base = status_kb("VmRSS:");
    fn(r, base);
    if (write(fd[1], &r, sizeof r) != sizeof r) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  Run r;
  if (read(fd[0], &r, sizeof r) != sizeof r) std::fprintf(stderr, "child failed\n");
  close(fd[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  return r;
}

void bench(const std::string& name, const TriangleSoup& soup, int resolution, const std::string& out_dir) {
  Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (std::size_t v = 0; v < soup.vertex_count(); ++v)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], soup.positions[3 * v + a]), hi[a] = std::max(hi[a], soup.positions[3 * v + a]);
  GridParams gp;
  gp.resolution = resolution;
  const double h = make_grid(lo, hi, gp).h;
  const ReferenceSurface ref(soup.positions, soup.triangles);
  const Mesh input = build_mesh(soup);

  const Run ours = in_child([&](Run& r, long base) {
    Mesh m = input;
    Context ctx;
    ctx.log().set_level(spdlog::level::warn);
    WrapParams p;
    p.resolution = resolution;
    const double t0 = now();
    const WrapResult w = wrap(m, p, ctx);
    const double t1 = now();
    r.t1 = w.time_dexels_s;
    r.t2 = (t1 - t0) - w.time_dexels_s;
    r.peak_mb = (status_kb("VmHWM:") - base) / 1024.0;
    r.features = double(w.surface.edge_points + w.surface.corner_points);
    std::printf("  wrap phases: dexels %.3f s (%zu raw hits, %zu lines rebuilt), band %.3f s (%zu cells), cells %.3f s, flips %.3f s, "
                "mesh build %.3f s\n",
                w.dexels.time_s, w.dexels.raw_hits, w.dexels.lines_rebuilt, w.surface.time_band_s, w.surface.band_cells,
                w.surface.time_cells_s, w.surface.time_flip_s, w.surface.time_mesh_s);
    std::fflush(stdout);
    const TriangleSoup out = to_soup(m);
    quality(out, ref, r);
    if (!out_dir.empty()) io::write_mesh(out, std::filesystem::path(out_dir) / (name + "_wrap.stl"));
  });
  const Run vdb = in_child([&](Run& r, long base) {
    openvdb::initialize();
    std::vector<openvdb::Vec3s> pts(soup.vertex_count());
    std::vector<openvdb::Vec3I> tris(soup.triangle_count());
    for (std::size_t v = 0; v < pts.size(); ++v)
      pts[v] = openvdb::Vec3s(float(soup.positions[3 * v]), float(soup.positions[3 * v + 1]), float(soup.positions[3 * v + 2]));
    for (std::size_t t = 0; t < tris.size(); ++t)
      tris[t] = openvdb::Vec3I(soup.triangles[3 * t], soup.triangles[3 * t + 1], soup.triangles[3 * t + 2]);
    const auto xform = openvdb::math::Transform::createLinearTransform(h);
    const double t0 = now();
    openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, pts, tris, 3.0f);
    const double t1 = now();
    std::vector<openvdb::Vec3s> opts;
    std::vector<openvdb::Vec3I> otris;
    std::vector<openvdb::Vec4I> oquads;
    openvdb::tools::volumeToMesh(*grid, opts, otris, oquads, 0.0, 0.0);
    const double t2 = now();
    r.t1 = t1 - t0, r.t2 = t2 - t1;
    r.peak_mb = (status_kb("VmHWM:") - base) / 1024.0;
    TriangleSoup out;
    out.positions.reserve(3 * opts.size());
    for (const auto& p : opts) out.positions.insert(out.positions.end(), {double(p[0]), double(p[1]), double(p[2])});
    for (const auto& t : otris) out.triangles.insert(out.triangles.end(), {t[0], t[1], t[2]});
    for (const auto& q : oquads) out.triangles.insert(out.triangles.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    quality(out, ref, r);
  });
  const double ours_t = ours.t1 + ours.t2, vdb_t = vdb.t1 + vdb.t2;
  std::printf("%-22s %5d %8.4g | %-6s %7.3f (%5.3f+%5.3f) %8.0f MB %9.0f faces  %s  dev %5.2f deg  >10deg %6.3f%%  %6.0f feature pts\n",
              name.c_str(), resolution, h, "wrap", ours_t, ours.t1, ours.t2, ours.peak_mb, ours.faces,
              ours.closed_manifold ? "closed+manifold" : "OPEN/NONMANIFOLD", ours.mean_dev_deg, 100 * ours.off10_share, ours.features);
  std::printf("%-22s %5s %8s | %-6s %7.3f (%5.3f+%5.3f) %8.0f MB %9.0f faces  %s  dev %5.2f deg  >10deg %6.3f%%\n", "", "", "",
              "vdb", vdb_t, vdb.t1, vdb.t2, vdb.peak_mb, vdb.faces, vdb.closed_manifold ? "closed+manifold" : "OPEN/NONMANIFOLD",
              vdb.mean_dev_deg, 100 * vdb.off10_share);
  std::printf("%-22s  speed-up (OpenVDB level set + mesh / wrap): %.1fx, memory ratio %.1fx\n", "", vdb_t / ours_t,
              vdb.peak_mb / std::max(1.0, ours.peak_mb));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : "";
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);  // the children write there
  std::printf("input                    res    voxel | tool   time s (phase1+phase2)  peak     output          closed       normal deviation vs input\n");
  std::printf("(phases: wrap = mesh_dexels + extract; vdb = meshToLevelSet + volumeToMesh)\n");
  if (!(argc > 2 && std::string(argv[2]) == "--no-torus")) bench("torus_1M", test::torus(3, 1, 1000, 500), 512, out_dir);
  const std::filesystem::path dir = MESHPREP_SHARED_MESHES_DIR;
  for (const auto& [file, res] : {std::pair<const char*, int>{"fandisk.off", 256}, {"thingi10k_1038439.stl", 128},
                                  {"motorBike.obj.gz", 512}}) {
    const auto path = dir / file;
    if (!std::filesystem::exists(path)) {
      std::printf("%-22s skipped (no %s)\n", file, path.c_str());
      continue;
    }
    bench(std::filesystem::path(file).stem().stem().string(), io::read_mesh(path), res, out_dir);
  }
  return 0;
}
