// CGAL's isotropic_remeshing as the benches run it (remesh_bench, resample_blends_bench): the
// soup into a Surface_mesh, sharp edges (30°) detected and constrained, `iterations` rounds at
// target length L; the result back as a soup, with the time of detection plus remeshing.
#pragma once

#include "pipeline/core/soup.h"
#include "pipeline/core/timer.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <cstdint>
#include <vector>

namespace meshprep::peers {

struct CgalRun {
  TriangleSoup soup;
  double time_s = 0;
};

inline CgalRun cgal_isotropic_remesh(const TriangleSoup& in, double L, int iterations) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
  namespace PMP = CGAL::Polygon_mesh_processing;
  CgalMesh cm;
  std::vector<CgalMesh::Vertex_index> vh;
  vh.reserve(in.vertex_count());
  for (std::size_t v = 0; v < in.vertex_count(); ++v)
    vh.push_back(cm.add_vertex(Kernel::Point_3(in.positions[3 * v], in.positions[3 * v + 1], in.positions[3 * v + 2])));
  for (std::size_t t = 0; t < in.triangle_count(); ++t)
    cm.add_face(vh[in.triangles[3 * t]], vh[in.triangles[3 * t + 1]], vh[in.triangles[3 * t + 2]]);
  CgalRun r;
  const Timer timer;
  auto eif = cm.add_property_map<CgalMesh::Edge_index, bool>("e:is_feature", false).first;
  PMP::detect_sharp_edges(cm, 30.0, eif);
  PMP::isotropic_remeshing(faces(cm), L, cm, CGAL::parameters::number_of_iterations(iterations).edge_is_constrained_map(eif));
  r.time_s = timer.elapsed_s();
  cm.collect_garbage();
  for (auto v : cm.vertices()) {
    const auto& p = cm.point(v);
    r.soup.positions.insert(r.soup.positions.end(), {p.x(), p.y(), p.z()});
  }
  for (auto f : cm.faces())
    for (auto v : CGAL::vertices_around_face(cm.halfedge(f), cm)) r.soup.triangles.push_back(std::uint32_t(v.idx()));
  return r;
}

}  // namespace meshprep::peers
