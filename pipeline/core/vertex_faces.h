// Vertex → faces adjacency of an indexed triangle list as CSR arrays (a counting sort of the
// corners by vertex): the faces of vertex v are faces[first[v] .. first[v + 1]), in ascending
// face order. Shared by the decimate stage's per-pass adjacency and the remesh stage's walk over
// its reference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshprep {

// `tri`: 3 vertex indices (< nv) per face, nf faces; `alive` (optional, one flag per face): faces
// with a zero flag are left out. `first` and `faces` are resized (their capacity is kept).
inline void build_vertex_faces(const std::uint32_t* tri, std::size_t nf, std::size_t nv, std::vector<std::uint32_t>& first,
                               std::vector<std::uint32_t>& faces, const std::uint8_t* alive = nullptr) {
  first.assign(nv + 1, 0);
  for (std::size_t f = 0; f < nf; ++f)
    if (!alive || alive[f])
      for (int k = 0; k < 3; ++k) ++first[tri[3 * f + k] + 1];
  for (std::size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  faces.resize(first[nv]);
  std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
  for (std::size_t f = 0; f < nf; ++f)
    if (!alive || alive[f])
      for (int k = 0; k < 3; ++k) faces[fill[tri[3 * f + k]]++] = static_cast<std::uint32_t>(f);
}

}  // namespace meshprep
