// Internals of the features stage shared by its translation units and its benchmark: the flat
// dihedral pass, vertex classification and the chaining of feature edges into lines.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshprep::features_detail {

// Why an edge is a feature (per edge index).
enum EdgeKind : std::uint8_t { kNone = 0, kDihedral = 1, kBoundary = 2, kRegionBorder = 3 };

// The dihedral pass over flat arrays, in parallel: kind per edge index. `normals` unit face
// normals by face index (zero = degenerate: such an edge is no dihedral feature); `region` the
// face region array (nullptr = one region). An interior edge is kDihedral when the normal angle
// is in (angle_deg, max_angle_deg], i.e. cos_max <= n0·n1 < cos_min.
std::vector<std::uint8_t> classify_edges(const Mesh& mesh, const std::vector<Vec3>& normals,
                                         const int* region, double angle_deg, double max_angle_deg);

// VertexClass per vertex index from the feature edges (kind != kNone).
std::vector<std::uint8_t> classify_vertices(const Mesh& mesh, const std::vector<std::uint8_t>& kind,
                                            double corner_angle_deg);

// Feature lines: line i has vertices[offsets[i] .. offsets[i+1]) in walking order (a closed line
// does not repeat its first vertex) and edges[edge_offsets[i] .. edge_offsets[i+1]).
struct LineSet {
  std::vector<std::uint32_t> offsets{0}, vertices;
  std::vector<std::uint32_t> edge_offsets{0}, edges;
  std::vector<std::uint8_t> closed;
  std::vector<double> length;
  std::vector<std::int32_t> edge_line;  // per edge index, -1 when not on a line
  std::size_t size() const { return closed.size(); }
  std::size_t edge_count(std::size_t i) const { return edge_offsets[i + 1] - edge_offsets[i]; }
};

// Chains feature edges through Line vertices. Ids are deterministic: lines leaving corners and
// ends first, by vertex index and then by the vertex's outgoing-halfedge order; then closed loops
// of line vertices, by their smallest vertex index.
LineSet chain_lines(const Mesh& mesh, const std::vector<std::uint8_t>& kind,
                    const std::vector<std::uint8_t>& vertex_class);

}  // namespace meshprep::features_detail
