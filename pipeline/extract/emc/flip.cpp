// The edge-flip step of Extended Marching Cubes (Kobbelt et al. 2001, §3.3): two fans of
// neighbouring feature cells share a base edge (a, b); flipping it to (f1, f2) connects the two
// feature points, so the feature line runs along mesh edges instead of zig-zagging over the
// fans. A flip is done only when both fans are feature fans, the new edge does not exist yet,
// neither a nor b drops below three faces, and neither new face turns against the old pair.
#include "pipeline/extract/emc/flip.h"

#include <algorithm>
#include <unordered_set>

namespace meshprep::emc {

std::size_t flip_fan_edges(std::span<const double> positions, std::span<std::uint32_t> triangles,
                           std::vector<FanBase>& bases, std::vector<std::array<std::uint32_t, 2>>& feature_edges) {
  std::sort(bases.begin(), bases.end(), [](const FanBase& x, const FanBase& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.tri < y.tri;
  });
  const std::size_t nv = positions.size() / 3;
  std::vector<std::uint16_t> valence(nv, 0);
  for (std::uint32_t v : triangles)
    if (valence[v] < 0xffff) ++valence[v];
  const auto P = [&](std::uint32_t v) { return Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]); };
  const auto normal = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) { return (P(y) - P(x)) % (P(z) - P(x)); };

  std::unordered_set<std::uint64_t> made;
  std::size_t flips = 0;
  for (std::size_t q = 0; q + 1 < bases.size(); ++q) {
    if (bases[q].a != bases[q + 1].a || bases[q].b != bases[q + 1].b) continue;
    std::uint32_t* t1 = &triangles[3 * std::size_t(bases[q].tri)];
    std::uint32_t* t2 = &triangles[3 * std::size_t(bases[q + 1].tri)];
    ++q;
    // Fan faces are (apex, a, b); the neighbour walks the base the other way.
    const std::uint32_t f1 = t1[0], a = t1[1], b = t1[2], f2 = t2[0];
    if (t2[1] != b || t2[2] != a || f1 == f2) continue;
    if (valence[a] < 4 || valence[b] < 4) continue;
    const std::uint64_t key = (std::uint64_t(std::min(f1, f2)) << 32) | std::max(f1, f2);
    if (made.count(key)) continue;
    const Vec3 n_old = normal(f1, a, b) + normal(f2, b, a);
    const Vec3 n1 = normal(f1, a, f2), n2 = normal(f2, b, f1);
    const double floor_area = 1e-3 * n_old.norm();  // no sliver that float output would flatten
    if (!((n1 | n_old) > 0) || !((n2 | n_old) > 0) || n1.norm() < floor_area || n2.norm() < floor_area) continue;
    t1[0] = f1, t1[1] = a, t1[2] = f2;
    t2[0] = f2, t2[1] = b, t2[2] = f1;
    --valence[a];
    --valence[b];
    made.insert(key);
    feature_edges.push_back({f1, f2});
    ++flips;
  }
  return flips;
}

}  // namespace meshprep::emc
