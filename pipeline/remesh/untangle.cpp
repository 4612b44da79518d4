// Crossings left by the rounds (remesh stage). Where two sheets of the reference lie closer than
// the chords of size L sag (L^2 / 8R on a radius R: a thin wall, a blade, a slot), two planar
// triangles on opposite sheets cut through each other although every vertex lies on its own
// sheet; a hollow ball with a wall of 0.002 at L = 0.2 crosses everywhere. No move fixes that at
// size L, but the sagitta falls with L^2: the faces of crossing pairs and their neighbours get
// half their size and the rounds run again (remesh.cpp, Rounds::untangle), until no crossing is
// left or the count stops falling (a round that does not lower it is undone; the input's own
// crossings stay). Measured: fandisk at half the default size 1 pair -> 0, the wheel part 6 -> 0.
#include "pipeline/remesh/detail.h"

#include <algorithm>

namespace meshprep::remesh_detail {

std::size_t shrink_sizes_at(State& s, const std::vector<FaceHandle>& faces, double factor, double floor_size) {
  Mesh& m = s.mesh;
  std::vector<std::uint8_t> done(m.n_vertices(), 0);
  std::size_t shrunk = 0;
  auto shrink = [&](VertexHandle v) {
    if (done[static_cast<std::size_t>(v.idx())]) return;
    done[static_cast<std::size_t>(v.idx())] = 1;
    double& size = m.property(s.size, v);
    const double to = std::max(factor * size, floor_size);
    if (to < size) size = to, ++shrunk;
  };
  // The crossing faces' vertices and their neighbours: a crossing's chord spans the faces around.
  for (const FaceHandle f : faces) {
    if (m.status(f).deleted()) continue;
    for (auto v : m.fv_range(f)) {
      shrink(v);
      for (auto w : m.vv_range(v)) shrink(w);
    }
  }
  return shrunk;
}

}  // namespace meshprep::remesh_detail
