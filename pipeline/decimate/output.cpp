// Output of the decimate stage: the alive faces of the flat state become a halfedge mesh again
// (regions kept, feature flags restored by vertex pair), and the achieved distance is measured.
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/decimate/detail.h"

#include <algorithm>
#include <map>

namespace meshprep::decimate_detail {

Mesh rebuild_decimated(const State& s, const Mesh& input, bool write_properties, Context& ctx, std::vector<std::uint32_t>* state_of_out) {
  TriangleSoup soup;
  std::vector<std::uint32_t> index(s.pos.size(), kNone), state_of;
  const std::size_t m = s.tri.size() / 3;
  soup.triangles.reserve(3 * s.live_faces);
  soup.face_region.reserve(s.live_faces);
  for (std::size_t f = 0; f < m; ++f) {
    if (!s.face_alive[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = s.tri[3 * f + k];
      if (index[v] == kNone) {
        index[v] = static_cast<std::uint32_t>(state_of.size());
        state_of.push_back(v);
        soup.positions.insert(soup.positions.end(), {s.pos[v][0], s.pos[v][1], s.pos[v][2]});
      }
      soup.triangles.push_back(index[v]);
    }
    soup.face_region.push_back(s.region[f]);
  }
  soup.region_names = region_names(input);
  BuildStats stats;
  Mesh out = build_mesh(soup, &stats);
  if (stats.vertices_split || stats.faces_isolated || stats.invalid_faces_skipped)
    ctx.log().warn("decimate: rebuilding the mesh split {} vertices, isolated {} faces, skipped {} faces",
                   stats.vertices_split, stats.faces_isolated, stats.invalid_faces_skipped);
  if (out.n_vertices() > state_of.size()) {  // copies made by the builder map back by position
    std::map<std::array<double, 3>, std::uint32_t> by_position;
    for (std::uint32_t v : state_of) by_position.emplace(std::array<double, 3>{s.pos[v][0], s.pos[v][1], s.pos[v][2]}, v);
    for (std::size_t v = state_of.size(); v < out.n_vertices(); ++v) {
      const Vec3& p = out.point(VertexHandle(static_cast<int>(v)));
      state_of.push_back(by_position.at({p[0], p[1], p[2]}));
    }
  }
  if (write_properties) write_features(s, out, state_of);
  if (state_of_out) *state_of_out = std::move(state_of);
  return out;
}

double measure_forward_error(const Mesh& out, const ReferenceSurface& ref) {
  return parallel_reduce_range(
      out.n_faces(), 0.0,
      [&](std::size_t b, std::size_t e) {
        double worst = 0;
        for (std::size_t f = b; f < e; ++f) {
          Vec3 q[3];
          int k = 0;
          for (auto v : out.fv_range(FaceHandle(static_cast<int>(f)))) q[k++] = out.point(v);
          const Vec3 samples[7] = {q[0], q[1], q[2], 0.5 * (q[0] + q[1]), 0.5 * (q[1] + q[2]), 0.5 * (q[2] + q[0]),
                                   (q[0] + q[1] + q[2]) / 3.0};
          for (const Vec3& x : samples) worst = std::max(worst, ref.closest_point(x).distance);
        }
        return worst;
      },
      [](double a, double c) { return std::max(a, c); }, 256);
}

}  // namespace meshprep::decimate_detail
