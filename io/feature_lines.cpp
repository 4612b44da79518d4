// Feature line writers (.eMesh for OpenFOAM's snappyHexMesh, OBJ polylines). The eMesh layout is
// OpenFOAM's edgeMesh stream: FoamFile header (class featureEdgeMesh), then `N ( (x y z) ... )`
// and `M ( (a b) ... )` with 0-based point indices.
#include "io/feature_lines.h"

#include "io/atomic_file.h"
#include "io/detail/formats.h"
#include "io/vtp.h"
#include "pipeline/core/error.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <unordered_map>

namespace meshprep::io {

namespace {

// Points of all lines with exact duplicates merged, and each line's point indices.
struct Indexed {
  std::vector<Vec3> points;
  std::vector<std::vector<std::uint32_t>> lines;
  std::size_t edges = 0;
};

struct PointKey {
  std::uint64_t x, y, z;
  bool operator==(const PointKey&) const = default;
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    return static_cast<std::size_t>(k.x * 0x9E3779B97F4A7C15ull ^ (k.y + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^ k.z);
  }
};

PointKey key_of(const Vec3& p) {
  PointKey k{};
  // +0.0 so that -0.0 and 0.0 are the same point.
  const double c[3] = {p[0] + 0.0, p[1] + 0.0, p[2] + 0.0};
  std::memcpy(&k.x, &c[0], 8);
  std::memcpy(&k.y, &c[1], 8);
  std::memcpy(&k.z, &c[2], 8);
  return k;
}

Indexed index_lines(const std::vector<FeatureLine>& lines) {
  Indexed out;
  std::unordered_map<PointKey, std::uint32_t, PointKeyHash> ids;
  for (const FeatureLine& line : lines) {
    auto& ix = out.lines.emplace_back();
    if (line.points.size() < 2) continue;
    for (const Vec3& p : line.points) {
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw Error(ExitCode::Processing, "feature line " + std::to_string(line.id), "point is not finite");
      auto [it, inserted] = ids.try_emplace(key_of(p), static_cast<std::uint32_t>(out.points.size()));
      if (inserted) out.points.push_back(p);
      ix.push_back(it->second);
    }
    out.edges += ix.size() - 1 + (line.closed && ix.size() > 2 ? 1 : 0);
  }
  return out;
}

void append_point(std::string& out, const Vec3& p, char sep) {
  for (int k = 0; k < 3; ++k) {
    if (k) out += sep;
    append_double(out, p[k]);
  }
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

std::string feature_lines_emesh_text(const std::vector<FeatureLine>& lines, const std::string& object_name) {
  const Indexed ix = index_lines(lines);
  std::string out;
  out.reserve(64 * ix.points.size() + 24 * ix.edges + 512);
  out += "/*--------------------------------*- C++ -*----------------------------------*\\\n"
         "  Feature lines written by meshprep: ";
  append_uint(out, lines.size());
  out += " lines\n\\*---------------------------------------------------------------------------*/\n"
         "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       featureEdgeMesh;\n"
         "    object      ";
  // A FoamFile word: no blanks, quotes, braces or semicolons.
  for (char ch : object_name)
    out += std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-' ? ch : '_';
  out += ";\n}\n\n// points\n";
  append_uint(out, ix.points.size());
  out += "\n(\n";
  for (const Vec3& p : ix.points) {
    out += '(';
    append_point(out, p, ' ');
    out += ")\n";
  }
  out += ")\n\n// edges\n";
  append_uint(out, ix.edges);
  out += "\n(\n";
  auto edge = [&](std::uint32_t a, std::uint32_t b) {
    out += '(';
    append_uint(out, a);
    out += ' ';
    append_uint(out, b);
    out += ")\n";
  };
  for (std::size_t i = 0; i < ix.lines.size(); ++i) {
    const auto& l = ix.lines[i];
    for (std::size_t k = 1; k < l.size(); ++k) edge(l[k - 1], l[k]);
    if (lines[i].closed && l.size() > 2) edge(l.back(), l.front());
  }
  out += ")\n";
  return out;
}

std::string feature_lines_obj_text(const std::vector<FeatureLine>& lines) {
  const Indexed ix = index_lines(lines);
  std::string out;
  out.reserve(64 * ix.points.size() + 16 * ix.edges + 64 * lines.size());
  out += "# meshprep feature lines: ";
  append_uint(out, lines.size());
  out += " lines, ";
  append_uint(out, ix.points.size());
  out += " points\n";
  for (const Vec3& p : ix.points) {
    out += "v ";
    append_point(out, p, ' ');
    out += '\n';
  }
  for (std::size_t i = 0; i < ix.lines.size(); ++i) {
    const auto& l = ix.lines[i];
    if (l.size() < 2) continue;
    out += "g line_";
    out += std::to_string(lines[i].id);
    out += "\nl";
    for (std::uint32_t id : l) {
      out += ' ';
      append_uint(out, id + 1ull);
    }
    if (lines[i].closed && l.size() > 2) {
      out += ' ';
      append_uint(out, l.front() + 1ull);
    }
    out += '\n';
  }
  return out;
}

VtpPolyData feature_lines_vtp(const std::vector<FeatureLine>& lines) {
  const Indexed ix = index_lines(lines);
  VtpPolyData d;
  d.points.reserve(3 * ix.points.size());
  for (const Vec3& p : ix.points) d.points.insert(d.points.end(), {p[0], p[1], p[2]});
  std::vector<std::int32_t> id;
  std::vector<std::uint8_t> closed;
  for (std::size_t i = 0; i < ix.lines.size(); ++i) {
    std::vector<std::uint32_t> l = ix.lines[i];
    if (l.size() < 2) continue;
    if (lines[i].closed && l.size() > 2) l.push_back(l.front());  // a VTK polyline closes by repeating its first point
    d.lines.push_back(std::move(l));
    id.push_back(lines[i].id);
    closed.push_back(lines[i].closed ? 1 : 0);
  }
  d.cell_data.push_back({"line_id", 1, std::move(id)});
  d.cell_data.push_back({"closed", 1, std::move(closed)});
  return d;
}

void write_feature_lines_emesh(const std::vector<FeatureLine>& lines, const std::filesystem::path& path) {
  write_file_atomic(path, feature_lines_emesh_text(lines, path.filename().string()));
}

void write_feature_lines_obj(const std::vector<FeatureLine>& lines, const std::filesystem::path& path) {
  write_file_atomic(path, feature_lines_obj_text(lines));
}

bool is_supported_feature_lines_path(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  return ext == ".emesh" || ext == ".obj" || ext == ".vtp";
}

void write_feature_lines(const std::vector<FeatureLine>& lines, const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".emesh") return write_feature_lines_emesh(lines, path);
  if (ext == ".obj") return write_feature_lines_obj(lines, path);
  if (ext == ".vtp") return write_vtp(feature_lines_vtp(lines), path);
  throw Error(ExitCode::InvalidJob, path.string(),
              "unknown feature line format '" + path.extension().string() + "' (use .eMesh, .obj or .vtp)");
}

}  // namespace meshprep::io
