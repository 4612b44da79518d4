// Blend pictures (issue 15): writes a mesh as an ASCII PLY whose faces carry the detected blend
// they belong to (`int label`, -1 = none) and a colour (`uchar red green blue`, one hue per
// blend, grey for none), for scripts/render_ply.py to draw.
//   blend_picture MESH OUT.ply          clean → detect_features → detect_blends (the detected strips)
//   blend_picture MESH OUT.ply after    clean → detect_features → resample_blends (faces labelled by
//                                       f:blend - 1, the resampled fishbone grids)
// Prints one line per blend: index, radius, faces, kind (and for `after` whether it was resampled
// and its face counts). Default parameters throughout.
// The pictures in docs/images/ (from /work/main, after `ninja -C build-h2 blend_picture`):
//   M=../shared/data/meshes; B=build-h2/bench/blend_picture; R="python3 scripts/render_ply.py"
//   $B $M/091_wheel_assembly_part.stl /tmp/wheel.ply && $R /tmp/wheel.ply docs/images/blends_wheel_part.png
//   $B $M/091_wheel_assembly_part.stl /tmp/wheel_after.ply after &&
//     $R /tmp/wheel_after.ply docs/images/blends_wheel_part_resampled.png
//   $B $M/abc3.stl /tmp/abc3.ply && $R /tmp/abc3.ply docs/images/blends_abc3.png --view=0.5,-1.4,0.7
//   $B $M/flange.stl.gz /tmp/flange_after.ply after &&
//     $R /tmp/flange_after.ply docs/images/blends_flange_resampled.png --size 800 --edges
//   close-ups of blend 1 with edges: $R /tmp/wheel.ply docs/images/blends_wheel_part_closeup.png --size 900
//     --zoom 5 --at 79,-59,57 --edges (and /tmp/wheel_after.ply → blends_wheel_part_resampled_closeup.png)
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <fstream>
#include <string>
#include <vector>

#include "io/mesh_io.h"
#include "pipeline/clean.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/features.h"
#include "pipeline/resample_blends.h"
#include "pipeline/resample_blends/detect.h"

using namespace meshprep;

namespace {

struct Rgb {
  int r, g, b;
};

// A distinct, saturated colour for blend k: hues spaced by the golden angle, alternating value.
Rgb blend_colour(int k) {
  const double h = std::fmod(0.07 + 0.6180339887498949 * k, 1.0) * 6.0;
  const double s = 0.75, v = (k % 2 == 0) ? 0.95 : 0.80;
  const int i = static_cast<int>(h) % 6;
  const double f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (i) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  return {static_cast<int>(std::lround(255 * r)), static_cast<int>(std::lround(255 * g)),
          static_cast<int>(std::lround(255 * b))};
}

constexpr Rgb kGrey{200, 200, 200};

const char* kind_of(const blends::Blend& b) {
  if (b.spine.empty()) return "unfitted";
  return b.closed_spine ? (b.closed_profile ? "torus" : "closed_fillet") : (b.closed_profile ? "cylinder" : "fillet");
}

// Writes the non-deleted vertices and faces; per face (by f.idx()) its label (-1 = none) and the
// blend whose colour it gets (-1 = grey).
void write_ply(const Mesh& mesh, const std::vector<int>& label, const std::vector<int>& colour,
               const std::string& path) {
  std::vector<int> vmap(mesh.n_vertices(), -1);
  int nv = 0, nf = 0;
  for (auto v : mesh.vertices()) vmap[static_cast<std::size_t>(v.idx())] = nv++;
  for ([[maybe_unused]] auto f : mesh.faces()) ++nf;
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "ply\nformat ascii 1.0\ncomment meshprep bench/blend_picture: label = blend index, -1 = none\n"
      << "element vertex " << nv << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << nf << "\nproperty list uchar int vertex_indices\nproperty int label\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  char buf[128];
  for (auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", p[0], p[1], p[2]);
    out << buf;
  }
  for (auto f : mesh.faces()) {
    out << "3";
    for (auto v : mesh.fv_range(f)) out << ' ' << vmap[static_cast<std::size_t>(v.idx())];
    const int l = label[static_cast<std::size_t>(f.idx())];
    const int ci = colour[static_cast<std::size_t>(f.idx())];
    const Rgb c = ci < 0 ? kGrey : blend_colour(ci);
    out << ' ' << l << ' ' << c.r << ' ' << c.g << ' ' << c.b << '\n';
  }
  if (!out) throw std::runtime_error("error writing " + path);
}

int run(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (argc == 4 && std::string(argv[3]) != "after")) {
    std::fprintf(stderr, "usage: %s MESH OUT.ply [after]\n", argv[0]);
    return 2;
  }
  const bool after = argc == 4;
  Mesh mesh = build_mesh(io::read_mesh(argv[1]));
  clean(mesh, CleanParams{});
  detect_features(mesh, FeaturesParams{});
  std::printf("%s: %zu faces after clean, bbox diagonal %.6g (%s)\n", argv[1], mesh.n_faces(), bbox_diagonal(mesh),
              after ? "resample_blends" : "detect_blends");
  std::vector<int> label, colour;
  if (!after) {
    const std::vector<blends::Blend> found = blends::detect_blends(mesh, blends::BlendDetectParams{});
    label.assign(mesh.n_faces(), -1);
    std::size_t in_blends = 0;
    for (std::size_t k = 0; k < found.size(); ++k) {
      const blends::Blend& b = found[k];
      for (int f : b.faces) label[static_cast<std::size_t>(f)] = static_cast<int>(k);
      in_blends += b.faces.size();
      std::printf("blend %zu radius %.6g [%.6g, %.6g] faces %zu kind %s ribs %zu\n", k, b.radius, b.radius_min,
                  b.radius_max, b.faces.size(), kind_of(b), b.spine.size());
    }
    std::printf("%zu blends, %zu of %zu faces\n", found.size(), in_blends, mesh.n_faces());
    colour = label;
  } else {
    const ResampleBlendsResult r = resample_blends(mesh, ResampleBlendsParams{});
    label.assign(mesh.n_faces(), -1);
    colour.assign(mesh.n_faces(), -1);
    // f:blend = k numbers the resampled blends in report order (skipped ones get no k); the
    // colour follows the report index, the detection order, so a blend keeps its colour from
    // the detected picture.
    std::vector<int> report_of_mark;
    for (std::size_t i = 0; i < r.blends.size(); ++i)
      if (r.blends[i].resampled) report_of_mark.push_back(static_cast<int>(i));
    std::vector<std::size_t> marked(report_of_mark.size(), 0);
    OpenMesh::FPropHandleT<int> fb;
    if (mesh.get_property_handle(fb, kFaceBlend))
      for (auto f : mesh.faces()) {
        const int k = mesh.property(fb, f);
        if (k <= 0 || static_cast<std::size_t>(k) > marked.size()) continue;
        label[static_cast<std::size_t>(f.idx())] = k - 1;
        colour[static_cast<std::size_t>(f.idx())] = report_of_mark[static_cast<std::size_t>(k - 1)];
        ++marked[static_cast<std::size_t>(k - 1)];
      }
    std::size_t k = 0;
    for (std::size_t i = 0; i < r.blends.size(); ++i) {
      const BlendReport& b = r.blends[i];
      if (b.resampled) {
        std::printf("blend %zu radius %.6g [%.6g, %.6g] faces %zu kind %s resampled label %zu faces_out %zu f:blend %zu\n", i,
                    b.radius, b.radius_min, b.radius_max, b.faces_in, b.kind.c_str(), k, b.faces_out,
                    k < marked.size() ? marked[k] : 0);
        ++k;
      } else {
        std::printf("blend %zu radius %.6g [%.6g, %.6g] faces %zu kind %s skipped: %s\n", i, b.radius, b.radius_min,
                    b.radius_max, b.faces_in, b.kind.c_str(), b.skipped_because.c_str());
      }
    }
    std::size_t total = 0;
    for (std::size_t m : marked) total += m;
    std::printf("%zu detected, %zu resampled, %zu skipped; faces %zu -> %zu, %zu marked f:blend\n", r.blends_detected,
                r.blends_resampled, r.blends_skipped, r.faces_in, r.faces_out, total);
  }
  write_ply(mesh, label, colour, argv[2]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "blend_picture: %s\n", e.what());
    return 1;
  }
}
