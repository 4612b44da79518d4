// Features for the decimate stage: taken from the mesh's "e:feature" / "e:feature_line" /
// "v:class" properties when present (the features stage writes them), else detected locally by
// dihedral angle; boundary edges and region borders are features always. Vertex classes follow
// Kobbelt et al. 1998's vertex types: smooth, on one feature line, corner (>= 3 feature edges, a
// line turning sharply, or two lines meeting) and line end; line vertices and line ends move only
// along their line, corners never.
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/decimate/detail.h"

#include <algorithm>
#include <cstdint>

namespace meshprep::decimate_detail {

// ---- FeatureEdges: linear probing over a power-of-two table, tombstones on erase.

void FeatureEdges::reset(std::size_t expected) {
  keys_.clear();
  lines_.clear();
  live_ = used_ = 0;
  rehash(expected);
}

void FeatureEdges::rehash(std::size_t expected) {
  std::size_t cap = 16;
  while (cap < 2 * expected + 16) cap *= 2;
  std::vector<std::uint64_t> old_keys(cap, kEmpty);
  std::vector<int> old_lines(cap, -1);
  old_keys.swap(keys_);
  old_lines.swap(lines_);
  live_ = used_ = 0;
  for (std::size_t i = 0; i < old_keys.size(); ++i)
    if (old_keys[i] != kEmpty && old_keys[i] != kTomb)
      insert(std::uint32_t(old_keys[i] >> 32), std::uint32_t(old_keys[i] & 0xffffffffu), old_lines[i]);
}

std::size_t FeatureEdges::find(std::uint64_t k) const {
  if (keys_.empty()) return kNoSlot;
  const std::size_t mask = keys_.size() - 1;
  for (std::size_t i = (k * 0x9E3779B97F4A7C15ull >> 17) & mask;; i = (i + 1) & mask) {
    if (keys_[i] == k) return i;
    if (keys_[i] == kEmpty) return kNoSlot;
  }
}

int FeatureEdges::line(std::uint32_t a, std::uint32_t b) const {
  const std::size_t i = find(key(a, b));
  return i == kNoSlot ? -1 : lines_[i];
}

void FeatureEdges::insert(std::uint32_t a, std::uint32_t b, int line_id) {
  const std::uint64_t k = key(a, b);
  if (const std::size_t i = find(k); i != kNoSlot) {
    lines_[i] = line_id;
    return;
  }
  if (2 * (used_ + 1) > keys_.size()) rehash(live_ + 1);
  const std::size_t mask = keys_.size() - 1;
  std::size_t i = (k * 0x9E3779B97F4A7C15ull >> 17) & mask;
  while (keys_[i] != kEmpty && keys_[i] != kTomb) i = (i + 1) & mask;
  if (keys_[i] == kEmpty) ++used_;
  keys_[i] = k;
  lines_[i] = line_id;
  ++live_;
}

void FeatureEdges::erase(std::uint32_t a, std::uint32_t b) {
  const std::size_t i = find(key(a, b));
  if (i == kNoSlot) return;
  keys_[i] = kTomb;
  --live_;
}

// ---- Detection and classification.

namespace {

// Unit normal per mesh face idx, in one uninitialised huge-page buffer (a zero-filled vector of
// 24 MB for 1M faces cost more in 4 KiB page faults than the normals' arithmetic); the state's
// faces are the mesh's in iteration order (the same index when the mesh has no deleted faces:
// then in parallel).
Buffer<Vec3> face_normals(const State& s, const Mesh& mesh) {
  Buffer<Vec3> normal = make_buffer<Vec3>(mesh.n_faces());
  auto of_state_face = [&](std::size_t k) {
    const std::uint32_t* t = &s.tri[3 * k];
    return geom::triangle_normal(s.pos[t[0]], s.pos[t[1]], s.pos[t[2]]);
  };
  if (s.tri.size() / 3 == mesh.n_faces()) {
    parallel_for_each_index(mesh.n_faces(), [&](std::size_t f) { normal[f] = of_state_face(f); });
    return normal;
  }
  std::fill(normal.get(), normal.get() + mesh.n_faces(), Vec3(0, 0, 0));
  std::size_t k = 0;
  for (auto f : mesh.faces()) normal[f.idx()] = of_state_face(k++);
  return normal;
}

// Vertex classes from the feature edges around each vertex: only the feature vertices' incidences
// are gathered (sorted by vertex, ties in the map's order), no per-vertex counters.
void classify(State& s, const std::vector<std::uint8_t>& given_class) {
  struct Incidence {
    std::uint32_t v, w;
    int line;
  };
  std::vector<Incidence> inc;
  inc.reserve(2 * s.features.size());
  s.features.for_each([&](std::uint32_t a, std::uint32_t b, int line_id) {
    inc.push_back({a, b, line_id});
    inc.push_back({b, a, line_id});
  });
  std::stable_sort(inc.begin(), inc.end(), [](const Incidence& x, const Incidence& y) { return x.v < y.v; });
  const double corner_rad = geom::deg_to_rad(s.params->corner_angle_deg);
  s.vclass.assign(s.pos.size(), std::uint8_t(VertexClass::Smooth));
  for (std::size_t i = 0; i < inc.size();) {
    std::size_t j = i;
    while (j < inc.size() && inc[j].v == inc[i].v) ++j;
    const std::uint32_t v = inc[i].v;
    VertexClass c = j - i == 1 ? VertexClass::LineEnd : VertexClass::Corner;
    if (j - i == 2) {
      const double turn = geom::angle_between(s.pos[v] - s.pos[inc[i].w], s.pos[inc[i + 1].w] - s.pos[v]);
      const bool two_lines = s.has_line_ids && inc[i].line != inc[i + 1].line;
      c = turn > corner_rad || two_lines ? VertexClass::Corner : VertexClass::Line;
    }
    s.vclass[v] = std::uint8_t(c);
    i = j;
  }
  // A class given by the features stage may only make a vertex more fixed, never freer.
  for (std::size_t v = 0; v < given_class.size(); ++v)
    if (given_class[v] == std::uint8_t(VertexClass::Corner) || given_class[v] == std::uint8_t(VertexClass::LineEnd))
      s.vclass[v] = given_class[v];
}

}  // namespace

bool init_features(State& s, const Mesh& mesh, const std::vector<std::uint32_t>& vertex_of) {
  OpenMesh::EPropHandleT<bool> feature_prop;
  OpenMesh::EPropHandleT<int> line_prop;
  OpenMesh::VPropHandleT<std::uint8_t> class_prop;
  const bool has_feature = mesh.get_property_handle(feature_prop, kEdgeFeature);
  s.has_line_ids = mesh.get_property_handle(line_prop, kEdgeFeatureLine);
  const bool has_class = mesh.get_property_handle(class_prop, kVertexClass);
  OpenMesh::FPropHandleT<int> region_prop;
  const bool has_region = mesh.get_property_handle(region_prop, kFaceRegion);
  const double cos_feature = std::cos(geom::deg_to_rad(s.params->feature_angle_deg));

  const Buffer<Vec3> normal = has_feature ? Buffer<Vec3>{} : face_normals(s, mesh);
  s.boundary.assign(s.pos.size(), 0);
  s.features.reset(1024);
  // Per edge (in parallel): 0 = none, 1 = feature, 2 = boundary (a feature too); then the few
  // flagged edges go into the map in edge order.
  std::vector<std::uint8_t> flag(mesh.n_edges(), 0);
  const bool has_status = mesh.has_edge_status();
  parallel_for_each_index(mesh.n_edges(), [&](std::size_t i) {
    const EdgeHandle e(static_cast<int>(i));
    if (has_status && mesh.status(e).deleted()) return;
    if (mesh.is_boundary(e)) {
      flag[i] = 2;
      return;
    }
    const auto h = mesh.halfedge_handle(e, 0);
    const FaceHandle f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    bool feature = false;
    if (has_region && mesh.property(region_prop, f0) != mesh.property(region_prop, f1)) feature = true;
    else if (has_feature) feature = mesh.property(feature_prop, e);
    else
      feature = OpenMesh::dot(normal[f0.idx()], normal[f1.idx()]) < cos_feature;
    flag[i] = feature;
  });
  for (std::size_t i = 0; i < flag.size(); ++i) {
    if (!flag[i]) continue;
    const EdgeHandle e(static_cast<int>(i));
    const auto h = mesh.halfedge_handle(e, 0);
    const std::uint32_t a = vertex_of[mesh.from_vertex_handle(h).idx()];
    const std::uint32_t b = vertex_of[mesh.to_vertex_handle(h).idx()];
    if (flag[i] == 2) s.boundary[a] = s.boundary[b] = 1;
    s.features.insert(a, b, s.has_line_ids ? mesh.property(line_prop, e) : -1);
  }
  std::vector<std::uint8_t> given;
  if (has_class) {
    given.assign(s.pos.size(), 0);
    for (auto v : mesh.vertices()) given[vertex_of[v.idx()]] = mesh.property(class_prop, v);
  }
  classify(s, given);
  return has_feature;
}

void write_features(const State& s, Mesh& out, const std::vector<std::uint32_t>& state_of) {
  OpenMesh::EPropHandleT<bool> feature_prop;
  OpenMesh::EPropHandleT<int> line_prop;
  OpenMesh::VPropHandleT<std::uint8_t> class_prop;
  if (!out.get_property_handle(feature_prop, kEdgeFeature)) out.add_property(feature_prop, kEdgeFeature);
  if (s.has_line_ids && !out.get_property_handle(line_prop, kEdgeFeatureLine))
    out.add_property(line_prop, kEdgeFeatureLine);
  if (!out.get_property_handle(class_prop, kVertexClass)) out.add_property(class_prop, kVertexClass);
  for (auto e : out.edges()) {
    const auto h = out.halfedge_handle(e, 0);
    const std::uint32_t a = state_of[out.from_vertex_handle(h).idx()];
    const std::uint32_t b = state_of[out.to_vertex_handle(h).idx()];
    const bool feature = s.features.contains(a, b);
    out.property(feature_prop, e) = feature;
    if (s.has_line_ids) out.property(line_prop, e) = feature ? s.features.line(a, b) : -1;
  }
  for (auto v : out.vertices()) out.property(class_prop, v) = s.vclass[state_of[v.idx()]];
}

}  // namespace meshprep::decimate_detail
