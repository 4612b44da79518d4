// Ear clipping (polygon.h).
#include "pipeline/core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace meshprep {
namespace {

constexpr double kInvalidEar = -std::numeric_limits<double>::infinity();
constexpr double kReflex = 1000;  // subtracted from the score of a reflex or non-empty ear
constexpr double kMinStrictAngle = 0.5;  // deg: strict ears are no slivers

double angle_deg(const Vec3& u, const Vec3& v) {
  return std::atan2(OpenMesh::cross(u, v).norm(), OpenMesh::dot(u, v)) * (180.0 / std::numbers::pi);
}

}  // namespace

bool ear_clip(const std::vector<Vec3>& p, std::vector<std::array<std::size_t, 3>>& out, bool strict,
              const std::function<bool(std::size_t, std::size_t)>& cuttable) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  Vec3 normal(0, 0, 0);
  for (std::size_t i = 0; i < n; ++i) normal += OpenMesh::cross(p[i], p[(i + 1) % n]);  // Newell
  std::vector<std::size_t> prev(n), next(n);
  for (std::size_t i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  // q inside triangle (a, b, c) seen along the normal (edges included).
  auto inside = [&](const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
    return OpenMesh::dot(OpenMesh::cross(b - a, q - a), normal) >= 0 && OpenMesh::dot(OpenMesh::cross(c - b, q - b), normal) >= 0 &&
           OpenMesh::dot(OpenMesh::cross(a - c, q - c), normal) >= 0;
  };
  // Min angle of the ear at i; kReflex less when reflex or containing another polygon vertex.
  auto score_of = [&](std::size_t i, std::size_t remaining) {
    const std::size_t a = prev[i], c = next[i];
    if (remaining > 3 && cuttable && !cuttable(a, c)) return kInvalidEar;
    const Vec3 &pa = p[a], &pb = p[i], &pc = p[c];
    const double m = std::min({angle_deg(pb - pa, pc - pa), angle_deg(pc - pb, pa - pb), angle_deg(pa - pc, pb - pc)});
    bool good = OpenMesh::dot(OpenMesh::cross(pb - pa, pc - pa), normal) > 0;
    for (std::size_t j = next[c]; good && j != a; j = next[j]) good = !inside(p[j], pa, pb, pc);
    if (strict) return good && m >= kMinStrictAngle ? m : kInvalidEar;
    return good ? m : m - kReflex;
  };
  std::size_t remaining = n;
  std::vector<double> score(n);
  for (std::size_t i = 0; i < n; ++i) score[i] = score_of(i, remaining);
  std::vector<std::uint8_t> alive(n, 1);
  while (remaining >= 3) {
    std::size_t best = 0;
    double best_score = kInvalidEar;
    for (std::size_t i = 0; i < n; ++i)
      if (alive[i] && score[i] > best_score) best_score = score[i], best = i;
    if (best_score == kInvalidEar) return false;
    const std::size_t a = prev[best], c = next[best];
    out.push_back({a, best, c});
    alive[best] = 0;
    next[a] = c;
    prev[c] = a;
    --remaining;
    if (remaining >= 3) {
      score[a] = score_of(a, remaining);
      score[c] = score_of(c, remaining);
    }
  }
  return true;
}

}  // namespace meshprep
