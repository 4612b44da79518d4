// The extractor of the `isosurface` and `wrap` stages: Extended Marching Cubes (Kobbelt, Botsch,
// Schwanecke, Seidel 2001, "Feature Sensitive Surface Extraction from Volume Data") on tri-dexel
// Hermite data (dexel.h); implemented in isosurface.cpp and emc/.
//
// Vertex signs come from the dexels (majority of the three lines through a vertex, grid-boundary
// vertices outside), every sign-change edge gets exactly one vertex (the dexel crossing in it, or
// a synthesized midpoint when the axes disagree), every cell face is resolved by one rule shared
// by both cells (asymptotic decider on the crossing positions), and each cell's patch is the set
// of closed loops of its face segments: the output is always closed, manifold and consistently
// oriented (outward). A loop whose crossing normals span a cone wider than feature_angle_deg is
// replaced by a fan around a feature point (least-squares intersection of the tangent planes,
// truncated-SVD pseudo-inverse, rank 2 = edge, rank 3 = corner); afterwards edges between two fans
// are flipped so that neighbouring feature points are connected along the feature.
// Only cells touched by crossings are visited (memory and time ∝ surface, not grid volume).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/extract/dexel.h"
#include "pipeline/extraction.h"

#include <cstddef>

namespace meshprep {

struct IsosurfaceParams {
  // A loop of a cell is a feature loop when the angle between two of its crossing normals exceeds
  // this, in degrees; 180 turns feature points off (plain Marching Cubes). Default 30, range (0, 180].
  double feature_angle_deg = 30;
  // A feature point is a corner when one of the loop's normals leaves the plane normal to the
  // feature edge direction by more than this angle, in degrees. Default 30, range (0, 90].
  double corner_angle_deg = 30;
  // Singular values of the tangent-plane system below this fraction of the largest are dropped
  // (the paper's 0.1 on unit normals: keeps the solve stable for two nearly parallel planes, so a
  // corner of nearly coplanar faces falls back to an edge point). Default 0.1, range [0, 1).
  double singular_value_threshold = 0.1;
  // A feature fan with a face of doubled area below 1e-3 cell² or turned against the normals at
  // its loop points is rejected (the loop keeps its plain triangulation).
  // Feature points are clamped into their cell enlarged by this many cells on every side (the
  // least-squares point of noisy normals can leave the cell and fold the fan). Default 0, range [0, 1].
  double feature_clamp_margin = 0;
  // Flip edges between fans so neighbouring feature points are connected. Default true.
  bool flip_features = true;
  // Crossings closer than this (grid units) to a grid vertex are moved to this distance, so the
  // corner-clipping triangles of a surface passing near a vertex keep an area of at least
  // ~clearance²/2 cell² and stay proper triangles when written as float (binary STL).
  // Default 0.01 (moves a point by at most 1% of a cell), range [0, 0.1].
  double vertex_clearance = 0.01;
  // Cap on output faces; past it Error(ResourceLimit). Default 50'000'000, range >= 1.
  std::size_t max_faces = 50'000'000;
  // The producer guarantees the three axes agree at every vertex and every sign-change edge has
  // its crossing (mesh_dexels does): vertex signs are then read off one line and the band needs
  // no closure pass. Default false (majority of three lines, closure), as for any TriDexel.
  bool consistent_dexels = false;
  // Write "e:feature" on edges between feature points and "v:class" (Line / Corner) on feature
  // points. Default true.
  bool write_feature_properties = true;
};

// The extractor settings of a stage's extraction parameters (the others at their defaults).
inline IsosurfaceParams emc_params(const ExtractionParams& p) {
  IsosurfaceParams e;
  e.feature_angle_deg = p.feature_angle_deg;
  e.corner_angle_deg = p.corner_angle_deg;
  e.singular_value_threshold = p.singular_value_threshold;
  e.flip_features = p.flip_features;
  e.max_faces = p.max_faces;
  return e;
}

// Extracts the surface of `dexels` into `out` (replaced). Throws Error(InvalidJob) on
// out-of-range params, Error(ResourceLimit) past max_faces, Cancelled when ctx is cancelled.
IsosurfaceResult extract_isosurface(const TriDexel& dexels, const IsosurfaceParams& params, Mesh& out, Context& ctx);

}  // namespace meshprep
