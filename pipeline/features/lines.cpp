// Feature graph of the features stage: the flat dihedral-angle pass (face normals precomputed
// into one array, edges classified in parallel by comparing n0·n1 against the cosines of the
// angle band, no trigonometry per edge), vertex classes by feature-edge count and turning angle,
// and the chaining of feature edges into polylines between corners and ends (pmp-library's
// features / Kobbelt & Botsch's feature graph).
#include "pipeline/features/detail.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"

#include <cmath>

namespace meshprep::features_detail {

std::vector<std::uint8_t> classify_edges(const Mesh& mesh, const std::vector<Vec3>& normals,
                                         const int* region, double angle_deg, double max_angle_deg) {
  const std::size_t ne = mesh.n_edges();
  std::vector<std::uint8_t> kind(ne, kNone);
  const double cos_min = std::cos(geom::deg_to_rad(angle_deg));
  // max_angle_deg == 180 must accept antiparallel normals whose dot is -1 up to rounding.
  const double cos_max = max_angle_deg >= 180 ? -2.0 : std::cos(geom::deg_to_rad(max_angle_deg));
  const bool check_deleted = mesh.has_edge_status();
  parallel_for_range(ne, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const EdgeHandle eh(static_cast<int>(i));
      if (check_deleted && mesh.status(eh).deleted()) continue;
      const FaceHandle f0 = mesh.face_handle(HalfedgeHandle(static_cast<int>(2 * i)));
      const FaceHandle f1 = mesh.face_handle(HalfedgeHandle(static_cast<int>(2 * i + 1)));
      if (!f0.is_valid() || !f1.is_valid()) {
        kind[i] = kBoundary;
        continue;
      }
      if (region && region[f0.idx()] != region[f1.idx()]) {
        kind[i] = kRegionBorder;
        continue;
      }
      const Vec3& n0 = normals[static_cast<std::size_t>(f0.idx())];
      const Vec3& n1 = normals[static_cast<std::size_t>(f1.idx())];
      const double d = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
      const bool degenerate = n0.sqrnorm() == 0 || n1.sqrnorm() == 0;
      if (!degenerate && d < cos_min && d >= cos_max) kind[i] = kDihedral;
    }
  }, 4096);
  return kind;
}

std::vector<std::uint8_t> classify_vertices(const Mesh& mesh, const std::vector<std::uint8_t>& kind,
                                            double corner_angle_deg) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint8_t> cls(nv, static_cast<std::uint8_t>(VertexClass::Smooth));
  const double corner_rad = geom::deg_to_rad(corner_angle_deg);
  parallel_for_each_index(nv, [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    if (mesh.status(v).deleted()) return;
    int degree = 0;
    VertexHandle ends[2];
    for (auto h : mesh.voh_range(v)) {
      if (!kind[static_cast<std::size_t>(h.idx()) >> 1]) continue;
      if (degree < 2) ends[degree] = mesh.to_vertex_handle(h);
      ++degree;
    }
    VertexClass c = VertexClass::Smooth;
    if (degree == 1) c = VertexClass::LineEnd;
    else if (degree >= 3) c = VertexClass::Corner;
    else if (degree == 2) {
      const Vec3& p = mesh.point(v);
      const double turn = geom::angle_between(p - mesh.point(ends[0]), mesh.point(ends[1]) - p);
      c = turn > corner_rad ? VertexClass::Corner : VertexClass::Line;
    }
    cls[i] = static_cast<std::uint8_t>(c);
  });
  return cls;
}

namespace {

class Chainer {
 public:
  Chainer(const Mesh& mesh, const std::vector<std::uint8_t>& kind, const std::vector<std::uint8_t>& cls)
      : mesh_(mesh), kind_(kind), cls_(cls) {
    lines_.edge_line.assign(mesh.n_edges(), -1);
  }

  // Starts a line on every unassigned feature edge leaving v.
  void start_at(VertexHandle v) {
    for (auto h : mesh_.voh_range(v))
      if (open(h)) walk(v, h);
  }

  LineSet take() { return std::move(lines_); }

 private:
  bool open(HalfedgeHandle h) const {
    const std::size_t e = static_cast<std::size_t>(h.idx()) >> 1;
    return kind_[e] && lines_.edge_line[e] < 0;
  }

  void walk(VertexHandle start, HalfedgeHandle h) {
    const auto id = static_cast<std::int32_t>(lines_.size());
    lines_.vertices.push_back(static_cast<std::uint32_t>(start.idx()));
    double length = 0;
    bool closed = false;
    while (true) {
      const std::size_t e = static_cast<std::size_t>(h.idx()) >> 1;
      lines_.edge_line[e] = id;
      lines_.edges.push_back(static_cast<std::uint32_t>(e));
      const VertexHandle v = mesh_.to_vertex_handle(h);
      length += (mesh_.point(v) - mesh_.point(mesh_.from_vertex_handle(h))).norm();
      if (v == start) { closed = true; break; }
      lines_.vertices.push_back(static_cast<std::uint32_t>(v.idx()));
      if (cls_[static_cast<std::size_t>(v.idx())] != static_cast<std::uint8_t>(VertexClass::Line)) break;
      HalfedgeHandle next;
      for (auto oh : mesh_.voh_range(v))
        if (open(oh)) { next = oh; break; }
      if (!next.is_valid()) break;
      h = next;
    }
    lines_.offsets.push_back(static_cast<std::uint32_t>(lines_.vertices.size()));
    lines_.edge_offsets.push_back(static_cast<std::uint32_t>(lines_.edges.size()));
    lines_.closed.push_back(closed);
    lines_.length.push_back(length);
  }

  const Mesh& mesh_;
  const std::vector<std::uint8_t>& kind_;
  const std::vector<std::uint8_t>& cls_;
  LineSet lines_;
};

}  // namespace

LineSet chain_lines(const Mesh& mesh, const std::vector<std::uint8_t>& kind,
                    const std::vector<std::uint8_t>& vertex_class) {
  Chainer chainer(mesh, kind, vertex_class);
  const auto line = static_cast<std::uint8_t>(VertexClass::Line);
  const auto smooth = static_cast<std::uint8_t>(VertexClass::Smooth);
  for (auto v : mesh.vertices())
    if (vertex_class[static_cast<std::size_t>(v.idx())] != line && vertex_class[static_cast<std::size_t>(v.idx())] != smooth)
      chainer.start_at(v);
  for (auto v : mesh.vertices())
    if (vertex_class[static_cast<std::size_t>(v.idx())] == line) chainer.start_at(v);
  return chainer.take();
}

}  // namespace meshprep::features_detail
