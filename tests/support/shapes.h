// Analytic test shapes with known normals, areas and volumes. Each returns a TriangleSoup with
// shared vertices and outward (counter-clockwise seen from outside) orientation.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <functional>

namespace meshprep::test {

// Axis-aligned box [lo, hi], each face split into n x n quads (2 triangles each).
TriangleSoup box(Vec3 lo = {0, 0, 0}, Vec3 hi = {1, 1, 1}, int n = 1);
// Closed cylinder along z from z0 to z1, `segments` around, `rings` along; caps fanned to a centre.
TriangleSoup cylinder(double radius = 1, double z0 = 0, double z1 = 2, int segments = 32, int rings = 4);
// Icosphere (subdivided icosahedron projected to the sphere): nearly uniform triangles.
TriangleSoup sphere(Vec3 center = {0, 0, 0}, double radius = 1, int subdivisions = 3);
// Torus around z (tube centre radius `major`, tube radius `minor`): an nu x nv quad grid, 2
// triangles each; smooth and curved everywhere (principal curvatures known), no features.
TriangleSoup torus(double major = 3, double minor = 1, int nu = 64, int nv = 32);
// A regular planar grid in z=0 over [0,w]x[0,h] with nx x ny quads: an open surface.
TriangleSoup grid(double w = 1, double h = 1, int nx = 4, int ny = 4);

// The faces of `s` whose centroid passes keep(centroid), with all of s's vertices (regions dropped).
TriangleSoup keep_faces(const TriangleSoup& s, const std::function<bool(const Vec3&)>& keep);

// Both soups in one (b's indices shifted; regions kept, b's region ids after a's).
TriangleSoup concat(const TriangleSoup& a, const TriangleSoup& b);

// Mean edge length of a soup (each triangle's three edges; interior edges count twice, which does
// not change the mean).
double mean_edge_length(const TriangleSoup& s);

// Build a Mesh directly (uses build_mesh).
Mesh to_mesh(const TriangleSoup& soup);

}  // namespace meshprep::test
