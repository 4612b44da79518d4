#include "pipeline/extract/emc/mesh.h"

#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <vector>

namespace meshprep::emc {

bool build_closed_mesh(std::span<const double> positions, std::span<const std::uint32_t> triangles,
                       std::span<const std::int32_t> face_region, const std::vector<std::string>& names, Mesh& out,
                       std::size_t& nonmanifold_vertices) {
  // The old mesh goes first (wrap's input: its memory would add to the pairing arrays' peak).
  // OpenMesh has no move assignment: the new one is built in place.
  out = Mesh();
  const std::size_t nf = triangles.size() / 3, nv = positions.size() / 3, nh = 3 * nf;
  if (!face_region.empty() && face_region.size() != nf) return false;
  if (nf == 0 || nh > 0x7fffffffu) return false;
  const std::uint32_t* T = triangles.data();
  // Outgoing halfedges per vertex (CSR) with their end vertices beside them, then each halfedge
  // u -> v finds its opposite v -> u among v's few outgoing ones.
  std::vector<std::uint32_t> first(nv + 1, 0);
  for (std::size_t h = 0; h < nh; ++h) {
    if (T[h] >= nv) return false;
    ++first[T[h] + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  const auto to = [&](std::size_t h) { return T[h - h % 3 + (h % 3 + 1) % 3]; };
  Buffer<std::uint32_t> out_he = make_buffer<std::uint32_t>(nh), out_to = make_buffer<std::uint32_t>(nh);
  {
    std::vector<std::uint32_t> cur(first.begin(), first.end() - 1);
    for (std::size_t h = 0; h < nh; ++h) {
      const std::uint32_t q = cur[T[h]]++;
      out_he[q] = static_cast<std::uint32_t>(h);
      out_to[q] = to(h);
    }
  }
  Buffer<std::uint32_t> opp = make_buffer<std::uint32_t>(nh);
  std::atomic<bool> ok{true};
  // Per vertex u: its outgoing list is contiguous, only the far vertex's list is looked up.
  parallel_for_range(nv, [&](std::size_t b, std::size_t e) {
    for (std::size_t u = b; u < e; ++u)
      for (std::uint32_t q = first[u]; q < first[u + 1]; ++q) {
        const std::uint32_t v = out_to[q];
        int found = 0;
        for (std::uint32_t r = first[v]; r < first[v + 1]; ++r)
          if (out_to[r] == u) opp[out_he[q]] = out_he[r], ++found;
        // Exactly one opposite and no second halfedge u -> v.
        int same = 0;
        for (std::uint32_t r = first[u]; r < first[u + 1]; ++r) same += out_to[r] == v;
        if (found != 1 || same != 1 || u == v) ok.store(false, std::memory_order_relaxed);
      }
  });
  if (!ok) return false;
  out_he.reset();
  out_to.reset();

  Mesh& m = out;
  // One resize of every property array, then all links written in parallel (new_vertex /
  // new_edge / new_face resize every property per element).
  // OpenMesh's arrays reserved, marked for huge pages while still untouched, then resized: the
  // resize faults in 2 MiB pages instead of 4 KiB ones (the faults were most of its time).
  m.reserve(nv, nh / 2, nf);
  m.resize(1, 1, 1);
  hint_huge_pages(&m.vertex(VertexHandle(0)), nv * sizeof(Mesh::Vertex));
  hint_huge_pages(&m.edge(EdgeHandle(0)), nh / 2 * sizeof(Mesh::Edge));
  hint_huge_pages(&m.face(FaceHandle(0)), nf * sizeof(Mesh::Face));
  hint_huge_pages(&m.point(VertexHandle(0)), nv * sizeof(Mesh::Point));
  hint_huge_pages(&m.normal(FaceHandle(0)), nf * sizeof(Mesh::Normal));
  hint_huge_pages(&m.status(HalfedgeHandle(0)), nh * sizeof(OpenMesh::Attributes::StatusInfo));
  hint_huge_pages(&m.status(EdgeHandle(0)), nh / 2 * sizeof(OpenMesh::Attributes::StatusInfo));
  hint_huge_pages(&m.status(FaceHandle(0)), nf * sizeof(OpenMesh::Attributes::StatusInfo));
  m.resize(nv, nh / 2, nf);
  const double* P = positions.data();
  parallel_for_each_index(nv, [&](std::size_t v) {
    m.set_point(VertexHandle(int(v)), Vec3(P[3 * v], P[3 * v + 1], P[3 * v + 2]));
  });
  // Edge e = the e-th halfedge h (in order) with h < opp[h]: chunk counts, prefix, numbering.
  Buffer<std::uint32_t> heh = make_buffer<std::uint32_t>(nh);
  constexpr std::size_t kBlock = std::size_t(1) << 16;
  const std::size_t nblocks = (nh + kBlock - 1) / kBlock;
  std::vector<std::uint32_t> block_edges(nblocks + 1, 0);
  parallel_for_each_index(nblocks, [&](std::size_t k) {
    std::uint32_t c = 0;
    for (std::size_t h = k * kBlock, e = std::min(nh, h + kBlock); h < e; ++h) c += opp[h] > h;
    block_edges[k + 1] = c;
  }, 1);
  for (std::size_t k = 0; k < nblocks; ++k) block_edges[k + 1] += block_edges[k];
  parallel_for_each_index(nblocks, [&](std::size_t k) {
    std::uint32_t edge = block_edges[k];
    for (std::size_t h = k * kBlock, e = std::min(nh, h + kBlock); h < e; ++h) {
      if (opp[h] < h) continue;
      heh[h] = 2 * edge, heh[opp[h]] = 2 * edge + 1;
      ++edge;
    }
  }, 1);
  opp.reset();
  parallel_for_each_index(nf, [&](std::size_t t) {
    const FaceHandle f(static_cast<int>(t));
    for (int k = 0; k < 3; ++k) {
      const std::size_t h = 3 * t + k;
      const HalfedgeHandle hh{static_cast<int>(heh[h])}, hn{static_cast<int>(heh[3 * t + (k + 1) % 3])};
      m.set_vertex_handle(hh, VertexHandle(int(to(h))));
      m.set_face_handle(hh, f);
      m.set_next_halfedge_handle(hh, hn);
    }
    m.set_halfedge_handle(f, HalfedgeHandle(int(heh[3 * t])));
  });
  for (std::size_t h = 0; h < nh; ++h) m.set_halfedge_handle(VertexHandle(int(T[h])), HalfedgeHandle(int(heh[h])));

  // Vertex fans: the faces met circulating from the vertex's halfedge must be all of its faces.
  const auto valence = [&](std::size_t v) { return first[v + 1] - first[v]; };
  nonmanifold_vertices = parallel_reduce_range(nv, std::size_t(0), [&](std::size_t b, std::size_t e) {
    std::size_t bad = 0;
    for (std::size_t v = b; v < e; ++v) {
      if (!valence(v)) continue;
      std::uint32_t n = 0;
      for (auto it = m.cvoh_begin(VertexHandle(int(v))); it.is_valid() && n <= valence(v); ++it) ++n;
      bad += n != valence(v);
    }
    return bad;
  }, [](std::size_t a, std::size_t b) { return a + b; });

  if (!face_region.empty()) {
    const auto region = region_property(m);
    parallel_for_each_index(nf, [&](std::size_t t) { m.property(region, FaceHandle(int(t))) = face_region[t]; });
  } else {
    region_property(m);
  }
  region_names(m) = names;
  return true;
}

}  // namespace meshprep::emc
