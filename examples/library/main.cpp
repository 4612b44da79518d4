// meshprep as a library: read a mesh, detect its feature lines, remesh it keeping them, write it,
// and measure how far the remeshed normals turned from the input's (the quality report).
//   remesh_report INPUT OUTPUT [EDGE_LENGTH]   (edge length in input units; default 1% of the
//   bounding-box diagonal). Prints the normal deviation's area-weighted p95 in degrees.
#include "io/mesh_io.h"
#include "pipeline/core/context.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/version.h"
#include "pipeline/features.h"
#include "pipeline/quality.h"
#include "pipeline/remesh.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s INPUT OUTPUT [EDGE_LENGTH]   (meshprep %s)\n", argv[0], MESHPREP_VERSION);
    return 2;
  }
  try {
    meshprep::Mesh mesh = meshprep::build_mesh(meshprep::io::read_mesh(argv[1]));
    const meshprep::ReferenceSurface input(mesh);  // a copy: the surface to measure against

    const meshprep::FeaturesResult features = meshprep::detect_features(mesh, {.angle_deg = 30});
    const double edge_length = argc == 4 ? std::stod(argv[3]) : 0;  // 0: target_edge_length_rel
    const meshprep::RemeshResult remeshed = meshprep::remesh(mesh, {.target_edge_length = edge_length});
    meshprep::io::write_mesh(meshprep::to_soup(mesh), argv[2]);

    meshprep::Context ctx;  // compute_quality takes one; a default Context logs nowhere
    const meshprep::QualityReport quality = meshprep::compute_quality(mesh, {}, &input, ctx);
    std::fprintf(stderr, "%zu feature edges, %zu -> %zu faces (edge length %g)\n", features.feature_edges,
                 remeshed.faces_in, remeshed.faces_out, remeshed.target_edge_length);
    std::printf("normal_deviation_p95_deg %.6g\n", quality.normal_deviation->all.p95_deg);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
