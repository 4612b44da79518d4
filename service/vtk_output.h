// The job's ParaView output (`output.vtp`): the output mesh with what the report measured, per face,
// so an engineer colours the surface by a quantity and finds the bad faces.
//   cell data:  region (Int32), normal_deviation_deg (largest over the face's samples; with a
//               reference), min_angle_deg, triangle_quality (OpenFOAM's, 1 equilateral, 0 collapsed),
//               feature_edges (how many of the face's edges are feature edges, 0-3),
//               self_intersecting (0/1; when the report checked), blend (the resampled blend a face
//               belongs to, 0 none; after resample_blends)
//   point data: kmin, kmax (principal curvatures, when the mesh still carries them), vertex_class
//               (0 smooth, 1 line, 2 corner, 3 line end; when features were detected)
//   field data: region_names (by region id)
#pragma once

#include "io/vtp.h"
#include "pipeline/core/mesh.h"
#include "pipeline/quality.h"

namespace meshprep::service {

// Points and faces in the mesh's order of non-deleted elements (the order of `fields`).
io::VtpPolyData mesh_vtp(const Mesh& mesh, const QualityFaceFields& fields);

}  // namespace meshprep::service
