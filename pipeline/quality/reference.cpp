// Output → reference sampling: normal deviation (Kobbelt & Botsch's normal noise: the angle
// between an output face's normal and the reference normal at the closest point of samples on
// the face) and the forward half of the two-sided distance, from one closest-point query per
// sample. Every query starts from the previous answer (hint_face: the last sample's face,
// faces being stored in spatially coherent order), which bounds Embree's search sphere from
// the first node on; the answer is the same as an unbounded search.
//
// Sharp edges: a sample in front of a reference crease is equally close to both sides; the
// query then takes the face whose normal is closest to the output face's normal (within the
// reference's tie tolerance), so a correctly placed output face reports 0, not the crease angle.
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/quality/detail.h"

#include <algorithm>
#include <cmath>

namespace meshprep {

std::string ReferenceOrientation::describe() const {
  if (nonmanifold_edges || inconsistent_edges || boundary_edges) {
    std::string s;
    auto part = [&](std::size_t n, const char* what) {
      if (n) s += (s.empty() ? "" : ", ") + std::to_string(n) + what;
    };
    part(inconsistent_edges, " edges whose faces are wound the same way");
    part(nonmanifold_edges, " non-manifold edges");
    part(boundary_edges, " boundary edges");
    return s;
  }
  return volume > 0 ? "closed, consistently oriented, outward" : "closed, consistently oriented, inward (negative volume)";
}

}  // namespace meshprep

namespace meshprep::quality_detail {

namespace {

// Edges of the reference as (face, face) pairs: bucket half-edges by their smaller vertex (a
// counting sort, O(F)), then match the larger vertex inside each small bucket.
struct RefEdge {
  std::uint32_t a, b;   // vertices, a < b
  std::uint32_t face;
  bool forward;         // the face runs a → b
};

}  // namespace

std::vector<RegionClass> reference_face_classes(const ReferenceSurface& reference, double feature_angle_deg,
                                                double flat_angle_deg, ReferenceOrientation* orientation) {
  const auto& tris = reference.triangles();
  const std::size_t nf = reference.face_count(), nv = reference.vertex_count();
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const std::uint32_t a = tris[i], b = tris[3 * (i / 3) + (i % 3 + 1) % 3];
    ++start[std::min(a, b) + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<RefEdge> edges(tris.size());
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const std::uint32_t a = tris[i], b = tris[3 * (i / 3) + (i % 3 + 1) % 3];
      edges[fill[std::min(a, b)]++] = {std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(i / 3), a < b};
    }
  }
  // Bend of a face: the largest normal turn across its edges, scaled from the local spacing
  // (centroid distance) to a fixed length, 1% of the bbox diagonal, so that the class does not
  // depend on the tessellation density: a finely tessellated cylinder is a blend, not flat.
  std::vector<double> max_bend(nf, 0.0);
  ReferenceOrientation orient;
  std::vector<std::uint8_t> feature_vertex(nv, 0);
  const double feature_rad = geom::deg_to_rad(feature_angle_deg);
  const double scale_length = 0.01 * reference.bbox_diagonal();
  auto centroid = [&](std::uint32_t f) {
    return (reference.vertex(tris[3 * f]) + reference.vertex(tris[3 * f + 1]) + reference.vertex(tris[3 * f + 2])) / 3.0;
  };
  for (std::size_t v = 0; v < nv; ++v) {
    auto* first = edges.data() + start[v];
    auto* last = edges.data() + start[v + 1];
    std::sort(first, last, [](const RefEdge& x, const RefEdge& y) { return x.b < y.b; });
    for (auto* g = first; g != last;) {  // one group = one geometric edge (v, g->b)
      auto* g_end = g;
      while (g_end != last && g_end->b == g->b) ++g_end;
      bool feature = g_end - g != 2;  // boundary and non-manifold edges bound a feature neighbourhood
      if (g->a != g->b) {  // a collapsed triangle's zero-length edge counts for nothing
        if (g_end - g == 1) ++orient.boundary_edges;
        if (g_end - g > 2) ++orient.nonmanifold_edges;
        if (g_end - g == 2 && g[0].forward == g[1].forward) ++orient.inconsistent_edges;
      }
      if (!feature) {
        const double bend = geom::angle_between(reference.face_normal(g[0].face), reference.face_normal(g[1].face));
        feature = bend > feature_rad;
        const double spacing = (centroid(g[0].face) - centroid(g[1].face)).norm();
        const double scaled = spacing > 0 ? geom::rad_to_deg(bend) * scale_length / spacing : 0.0;
        for (int k = 0; k < 2; ++k) max_bend[g[k].face] = std::max(max_bend[g[k].face], scaled);
      }
      if (feature) feature_vertex[g->a] = feature_vertex[g->b] = 1;
      g = g_end;
    }
  }
  if (orientation) {
    for (std::size_t f = 0; f < nf; ++f) {
      const Vec3 p0 = reference.vertex(tris[3 * f]), p1 = reference.vertex(tris[3 * f + 1]), p2 = reference.vertex(tris[3 * f + 2]);
      orient.volume += OpenMesh::dot(p0, OpenMesh::cross(p1, p2)) / 6.0;
    }
    *orientation = orient;
  }
  std::vector<RegionClass> classes(nf);
  parallel_for_each_index(nf, [&](std::size_t f) {
    const bool touches = feature_vertex[tris[3 * f]] || feature_vertex[tris[3 * f + 1]] || feature_vertex[tris[3 * f + 2]];
    classes[f] = touches ? RegionClass::Feature : (max_bend[f] < flat_angle_deg ? RegionClass::Flat : RegionClass::Blend);
  });
  return classes;
}

ForwardSamples sample_forward(const FlatMesh& mesh, const ReferenceSurface& reference,
                              const std::vector<RegionClass>& classes, const QualityParams& params,
                              bool orientation_free) {
  const auto bary = sample_barycentrics(params.samples_per_face);
  const std::size_t ns = bary.size(), nf = mesh.face_count();
  const std::vector<std::uint32_t> owner = vertex_owner_faces(mesh.triangles, mesh.vertex_count());
  ForwardSamples out;
  out.samples = ns * nf;
  out.deviation.resize(out.samples);
  out.region.resize(out.samples);
  struct Acc {
    double sum_wd = 0, sum_wd2 = 0, weight = 0, max_d = 0, max_dev = 0, opposed = 0;
  };
  const Acc acc = parallel_reduce_range(
      nf, Acc{},
      [&](std::size_t begin, std::size_t end) {
        Acc a;
        std::uint32_t previous = ~0u;  // the last answer seeds the next face's first query
        for (std::size_t f = begin; f < end; ++f) {
          const Vec3 p0 = mesh.corner(f, 0), p1 = mesh.corner(f, 1), p2 = mesh.corner(f, 2);
          const Vec3& n = mesh.normals[f];
          const double w = mesh.areas[f] / static_cast<double>(ns);
          ReferenceSurface::QueryOptions opt;
          opt.preferred_normal = n.sqrnorm() > 0 ? &n : nullptr;
          opt.hint_face = previous;
          for (std::size_t s = 0; s < ns; ++s) {
            const Vec3 x = bary[s][0] * p0 + bary[s][1] * p1 + bary[s][2] * p2;
            const ClosestPoint cp = reference.closest_point(x, opt);
            const std::size_t k = f * ns + s;
            if (!cp.found) {  // an empty reference: nothing to compare against
              out.deviation[k] = {0.f, 0.f};
              out.region[k] = static_cast<std::uint8_t>(RegionClass::Flat);
              continue;
            }
            opt.hint_face = previous = cp.face;
            const double raw = geom::rad_to_deg(geom::angle_between(n, cp.normal));
            const double dev = orientation_free ? std::min(raw, 180.0 - raw) : raw;
            a.opposed += raw > 90 ? w : 0;
            out.deviation[k] = {static_cast<float>(dev), static_cast<float>(w)};
            out.region[k] = static_cast<std::uint8_t>(classes[cp.face]);
            a.sum_wd += w * cp.distance;
            a.sum_wd2 += w * cp.distance * cp.distance;
            a.weight += w;
            a.max_d = std::max(a.max_d, cp.distance);
            a.max_dev = std::max(a.max_dev, dev);
          }
          opt.preferred_normal = nullptr;
          for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = mesh.triangles[3 * f + c];
            if (owner[v] != f) continue;
            const ClosestPoint cp = reference.closest_point(mesh.vertex(v), opt);
            if (cp.found) a.max_d = std::max(a.max_d, cp.distance);
          }
        }
        return a;
      },
      [](Acc x, const Acc& y) {
        x.sum_wd += y.sum_wd;
        x.sum_wd2 += y.sum_wd2;
        x.weight += y.weight;
        x.max_d = std::max(x.max_d, y.max_d);
        x.max_dev = std::max(x.max_dev, y.max_dev);
        x.opposed += y.opposed;
        return x;
      },
      64);
  out.sum_wd = acc.sum_wd;
  out.sum_wd2 = acc.sum_wd2;
  out.weight = acc.weight;
  out.max_distance = acc.max_d;
  out.max_deviation_deg = acc.max_dev;
  out.opposed_weight = acc.opposed;
  return out;
}

}  // namespace meshprep::quality_detail
