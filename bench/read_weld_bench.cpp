// Read + exact weld of a ~1M-triangle binary STL: meshprep's io::read_mesh against the peer,
// meshoptimizer (file read, binary STL parse into floats, meshopt_generateVertexRemap and the
// vertex/index remaps). Both run in the same process on the same file; best of N runs each.
// Usage: read_weld_bench [triangles_millions=1] [runs=5]
#include <meshoptimizer.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "io/mesh_io.h"

namespace fs = std::filesystem;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A torus tessellated as an nu x nv grid of quads (2 triangles each); every grid point is
// computed once, so shared corners are bit-identical and welding recovers nu*nv vertices.
// Offset from the origin so no coordinate is a signed zero (meshoptimizer compares bytes).
void write_torus_stl(const fs::path& path, int nu, int nv) {
  const double pi = std::numbers::pi;
  std::vector<float> grid(static_cast<std::size_t>(nu) * nv * 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * j / nv, r = 3 + std::cos(v);
      float* p = &grid[3 * (static_cast<std::size_t>(i) * nv + j)];
      p[0] = static_cast<float>(10 + r * std::cos(u));
      p[1] = static_cast<float>(20 + r * std::sin(u));
      p[2] = static_cast<float>(30 + std::sin(v));
    }
  const std::uint32_t n = 2u * static_cast<std::uint32_t>(nu) * static_cast<std::uint32_t>(nv);
  std::string out(80, ' ');
  out.replace(0, 22, "meshprep bench torus  ");
  out.append(reinterpret_cast<const char*>(&n), 4);
  out.reserve(84 + 50ull * n);
  auto corner = [&](int i, int j) { return &grid[3 * (static_cast<std::size_t>(i % nu) * nv + (j % nv))]; };
  auto tri = [&](const float* a, const float* b, const float* c) {
    const float normal[3] = {0, 0, 0};
    out.append(reinterpret_cast<const char*>(normal), 12);
    for (const float* p : {a, b, c}) out.append(reinterpret_cast<const char*>(p), 12);
    out.append(2, '\0');
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      tri(corner(i, j), corner(i + 1, j), corner(i + 1, j + 1));
      tri(corner(i, j), corner(i + 1, j + 1), corner(i, j + 1));
    }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(out.data(), 1, out.size(), f) != out.size()) {
    std::perror("write bench STL");
    std::exit(1);
  }
  std::fclose(f);
}

// The peer: what a meshoptimizer user writes to load and deduplicate a binary STL.
std::size_t peer_read_weld(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  const std::size_t size = fs::file_size(path);
  std::vector<char> data(size);
  if (!f || std::fread(data.data(), 1, size, f) != size) std::exit(1);
  std::fclose(f);
  std::uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  const std::size_t corners = 3ull * n;
  std::vector<float> verts(corners * 3);
  for (std::size_t t = 0; t < n; ++t) std::memcpy(&verts[9 * t], data.data() + 84 + 50 * t + 12, 36);
  std::vector<unsigned int> remap(corners);
  const std::size_t unique = meshopt_generateVertexRemap(remap.data(), nullptr, corners, verts.data(), corners, 12);
  std::vector<float> out_verts(unique * 3);
  std::vector<unsigned int> out_idx(corners);
  meshopt_remapVertexBuffer(out_verts.data(), verts.data(), corners, 12, remap.data());
  meshopt_remapIndexBuffer(out_idx.data(), static_cast<const unsigned int*>(nullptr), corners, remap.data());
  return unique;
}

}  // namespace

int main(int argc, char** argv) {
  const double millions = argc > 1 ? std::atof(argv[1]) : 1.0;
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const int nv = 500, nu = std::max(1, static_cast<int>(std::lround(millions * 1e6 / (2.0 * nv))));
  const fs::path dir = fs::temp_directory_path() / ("meshprep_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path stl = dir / "torus.stl";
  write_torus_stl(stl, nu, nv);

  double best_ours = 1e30, best_peer = 1e30;
  std::size_t ours_v = 0, peer_v = 0, tris = 0;
  for (int r = 0; r < runs; ++r) {  // interleaved, so both see the same machine state
    double t0 = now_s();
    meshprep::io::ReadInfo info;
    const meshprep::TriangleSoup soup = meshprep::io::read_mesh(stl, {}, &info);
    best_ours = std::min(best_ours, now_s() - t0);
    ours_v = soup.vertex_count();
    tris = soup.triangle_count();
    t0 = now_s();
    peer_v = peer_read_weld(stl);
    best_peer = std::min(best_peer, now_s() - t0);
  }
  fs::remove_all(dir);

  std::printf("read + exact weld, binary STL, %zu triangles (%.1f MB), best of %d\n", tris,
              (84.0 + 50.0 * static_cast<double>(tris)) / 1e6, runs);
  std::printf("  %-34s %10s %12s\n", "tool", "time_s", "vertices");
  std::printf("  %-34s %10.4f %12zu\n", "meshprep io::read_mesh", best_ours, ours_v);
  std::printf("  %-34s %10.4f %12zu\n", "meshoptimizer 0.18 (remap)", best_peer, peer_v);
  std::printf("  ratio meshprep/peer: %.2f   vertex counts %s\n", best_ours / best_peer,
              ours_v == peer_v ? "agree" : "DISAGREE");
  return ours_v == peer_v ? 0 : 1;
}
