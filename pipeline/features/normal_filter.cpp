// Bilateral normal filtering (Zheng et al. 2011), over flat arrays: a face-neighbour CSR (faces
// sharing a vertex, each once) with the static part of the weight (area x spatial Gaussian)
// precomputed, then `iterations` Jacobi passes in parallel that only evaluate the range term.
#include "pipeline/features/normal_filter.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace meshprep {

namespace {

struct FaceNeighbours {
  std::vector<std::uint32_t> offsets;  // nf + 1
  std::vector<std::uint32_t> faces;
  std::vector<float> weight;           // area_j * spatial Gaussian
};

// Unique faces sharing a vertex with f (f included), into `out`.
void vertex_neighbour_faces(const Mesh& mesh, FaceHandle f, std::vector<std::uint32_t>& out) {
  out.clear();
  for (auto v : mesh.fv_range(f))
    for (auto g : mesh.vf_range(v)) {
      const auto gi = static_cast<std::uint32_t>(g.idx());
      if (std::find(out.begin(), out.end(), gi) == out.end()) out.push_back(gi);
    }
}

FaceNeighbours build_neighbours(const Mesh& mesh, const std::vector<Vec3>& centroids,
                                const std::vector<double>& areas, double sigma_spatial) {
  const std::size_t nf = mesh.n_faces();
  FaceNeighbours nb;
  nb.offsets.assign(nf + 1, 0);
  parallel_for_range(nf, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> scratch;
    for (std::size_t i = b; i < e; ++i) {
      const FaceHandle f(static_cast<int>(i));
      if (mesh.status(f).deleted()) continue;
      vertex_neighbour_faces(mesh, f, scratch);
      nb.offsets[i + 1] = static_cast<std::uint32_t>(scratch.size());
    }
  });
  for (std::size_t i = 0; i < nf; ++i) nb.offsets[i + 1] += nb.offsets[i];
  nb.faces.resize(nb.offsets[nf]);
  nb.weight.resize(nb.offsets[nf]);
  const double inv_two_s2 = 1.0 / (2 * sigma_spatial * sigma_spatial);
  parallel_for_range(nf, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> scratch;
    for (std::size_t i = b; i < e; ++i) {
      const FaceHandle f(static_cast<int>(i));
      if (mesh.status(f).deleted()) continue;
      vertex_neighbour_faces(mesh, f, scratch);
      std::uint32_t k = nb.offsets[i];
      for (std::uint32_t j : scratch) {
        nb.faces[k] = j;
        nb.weight[k] = static_cast<float>(areas[j] * std::exp(-(centroids[i] - centroids[j]).sqrnorm() * inv_two_s2));
        ++k;
      }
    }
  });
  return nb;
}

// Mean distance between the centroids of edge-adjacent faces (the spatial scale).
double mean_adjacent_centroid_distance(const Mesh& mesh, const std::vector<Vec3>& centroids) {
  struct Acc { double sum = 0; std::size_t n = 0; };
  const Acc acc = parallel_reduce_range(
      mesh.n_edges(), Acc{},
      [&](std::size_t b, std::size_t e) {
        Acc a;
        for (std::size_t i = b; i < e; ++i) {
          const FaceHandle f0 = mesh.face_handle(HalfedgeHandle(static_cast<int>(2 * i)));
          const FaceHandle f1 = mesh.face_handle(HalfedgeHandle(static_cast<int>(2 * i + 1)));
          if (!f0.is_valid() || !f1.is_valid()) continue;
          a.sum += (centroids[f0.idx()] - centroids[f1.idx()]).norm();
          ++a.n;
        }
        return a;
      },
      [](Acc x, Acc y) { return Acc{x.sum + y.sum, x.n + y.n}; });
  return acc.n ? acc.sum / static_cast<double>(acc.n) : 0.0;
}

}  // namespace

BilateralNormalResult bilateral_filter_normals(const Mesh& mesh, const std::vector<double>& areas,
                                               std::vector<Vec3>& normals,
                                               const BilateralNormalParams& params, const Context& ctx) {
  BilateralNormalResult r;
  const std::size_t nf = mesh.n_faces();
  if (nf == 0) return r;
  std::vector<Vec3> centroids(nf, Vec3(0, 0, 0));
  parallel_for_each_index(nf, [&](std::size_t i) {
    const FaceHandle f(static_cast<int>(i));
    if (mesh.status(f).deleted()) return;
    Vec3 c(0, 0, 0);
    for (auto v : mesh.fv_range(f)) c += mesh.point(v);
    centroids[i] = c / 3.0;
  });
  r.sigma_spatial = params.sigma_spatial_rel * mean_adjacent_centroid_distance(mesh, centroids);
  if (!(r.sigma_spatial > 0)) return r;  // no interior edge: nothing to filter against
  const FaceNeighbours nb = build_neighbours(mesh, centroids, areas, r.sigma_spatial);
  const std::vector<Vec3> input = normals;
  std::vector<Vec3> next(nf);
  const double inv_two_r2 = 1.0 / (2 * params.sigma_normal * params.sigma_normal);
  for (int it = 0; it < params.iterations; ++it) {
    ctx.check_cancel();
    parallel_for_each_index(nf, [&](std::size_t i) {
      const Vec3& ni = normals[i];
      if (ni.sqrnorm() == 0) { next[i] = ni; return; }
      Vec3 sum(0, 0, 0);
      for (std::uint32_t k = nb.offsets[i]; k < nb.offsets[i + 1]; ++k) {
        const Vec3& nj = normals[nb.faces[k]];
        sum += (nb.weight[k] * std::exp(-(ni - nj).sqrnorm() * inv_two_r2)) * nj;
      }
      const double len = sum.norm();
      next[i] = len > 0 ? sum / len : ni;
    });
    normals.swap(next);
  }
  struct Acc { double sum = 0; std::size_t n = 0; };
  const Acc acc = parallel_reduce_range(
      nf, Acc{},
      [&](std::size_t b, std::size_t e) {
        Acc a;
        for (std::size_t i = b; i < e; ++i) {
          if (input[i].sqrnorm() == 0) continue;
          a.sum += geom::angle_between(input[i], normals[i]);
          ++a.n;
        }
        return a;
      },
      [](Acc x, Acc y) { return Acc{x.sum + y.sum, x.n + y.n}; });
  r.mean_change_deg = acc.n ? geom::rad_to_deg(acc.sum / static_cast<double>(acc.n)) : 0.0;
  return r;
}

}  // namespace meshprep
