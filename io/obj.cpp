// Wavefront OBJ: `v` and `f` (v, v/vt, v//vn, v/vt/vn; negative = relative to the last vertex),
// polygons triangulated, `g`/`o` names become regions (same name -> same region). Texture
// coordinates, normals, materials, smoothing groups, lines and points are ignored.
#include <string>

#include "io/detail/formats.h"
#include "io/detail/text_scanner.h"

namespace meshprep::io {

namespace {

constexpr std::size_t kMaxFaceCorners = 1 << 16;

bool is_identifier(std::string_view kw) {
  for (char c : kw)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (c >= '0' && c <= '9'))) return false;
  return !kw.empty() && !(kw[0] >= '0' && kw[0] <= '9');
}

// Parses the corners of an `f` line into `ids` (0-based, validated).
void read_face(TextScanner& s, std::size_t vertex_count, std::vector<std::uint32_t>& ids) {
  ids.clear();
  while (!s.at_eol()) {
    const std::int64_t raw = s.read_int("face vertex index");
    std::int64_t idx;
    if (raw > 0) idx = raw - 1;
    else if (raw < 0) idx = static_cast<std::int64_t>(vertex_count) + raw;
    else s.fail("face vertex index 0 (OBJ indices start at 1)");
    if (raw > 0 && idx >= static_cast<std::int64_t>(vertex_count))
      s.fail("face vertex index " + std::to_string(raw) + " is past the end: only " +
             std::to_string(vertex_count) + " vertices are defined so far");
    if (raw < 0 && idx < 0)
      s.fail("relative face vertex index " + std::to_string(raw) + " points before the first vertex (" +
             std::to_string(vertex_count) + " vertices defined so far)");
    if (ids.size() == kMaxFaceCorners) s.fail("face with more than 65536 corners");
    ids.push_back(static_cast<std::uint32_t>(idx));
    // Skip "/vt/vn" (their values are not needed, but they must not hide garbage).
    while (s.peek('/')) {
      s.advance();
      if (s.peek('/')) continue;
      if (s.at_delim()) break;
      s.read_int("texture/normal index");
    }
    if (!s.at_delim()) s.fail("malformed face corner");
  }
}

}  // namespace

TriangleSoup read_obj(std::string_view bytes, const ReadContext& ctx) {
  if (bytes.empty()) ctx.fail_byte(0, "empty file");
  TextScanner s(bytes, ctx.name);
  SoupBuilder b(ctx);
  // A vertex line takes at least 8 bytes ("v 0 0 0\n"): reserve from the data, not from guesses.
  b.soup.positions.reserve(bytes.size() / 32 * 3);
  b.soup.triangles.reserve(bytes.size() / 32 * 3);
  std::vector<std::uint32_t> ids;
  int region = -1;
  bool named_groups = false;
  auto fail = [&](ExitCode code, const std::string& why) { s.fail(code, why); };
  while (s.next_content_line('#')) {
    const std::string_view kw = s.token();
    if (kw == "v") {
      const double x = s.read_double("x"), y = s.read_double("y"), z = s.read_double("z");
      if (b.soup.positions.size() / 3 >= 0xFFFFFFFFu) s.fail(ExitCode::ResourceLimit, "more than 2^32 - 1 vertices");
      b.soup.positions.insert(b.soup.positions.end(), {x, y, z});
    } else if (kw == "f") {
      read_face(s, b.soup.positions.size() / 3, ids);
      if (region < 0) region = b.region_id("default");
      b.add_polygon(ids.data(), ids.size(), region, fail);
    } else if (kw == "g" || kw == "o") {
      const std::string_view name = s.rest();
      if (name.empty()) continue;  // a bare `g` keeps the current group
      named_groups = true;
      region = b.region_id(name);
    } else if (is_identifier(kw)) {
      s.skip_line();  // vt vn usemtl mtllib s l p and other statements meshprep does not need
    } else {
      s.fail("unexpected '" + std::string(kw.substr(0, 40)) + "' (not an OBJ statement)");
    }
  }
  if (!named_groups) {  // no groups in the file: no regions
    b.soup.face_region.clear();
    b.soup.region_names.clear();
  }
  finish_soup(b.soup, ctx, s.where());
  return std::move(b.soup);
}

std::string write_obj(const TriangleSoup& soup) {
  const std::vector<std::string> names = sanitized_region_names(soup);
  std::string out;
  out.reserve(soup.vertex_count() * 64 + soup.triangle_count() * 24);
  out += "# written by meshprep\n";
  for (std::size_t i = 0; i < soup.vertex_count(); ++i) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_double(out, soup.positions[3 * i + static_cast<std::size_t>(k)]);
    }
    out += '\n';
  }
  int current = -1;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    // Faces keep their order; a region that comes back gets the same `g` name again.
    if (soup.region(t) != current) {
      current = soup.region(t);
      out += "g " + names[static_cast<std::size_t>(current)] + "\n";
    }
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_uint(out, std::uint64_t{soup.triangles[3 * t + static_cast<std::size_t>(k)]} + 1);
    }
    out += '\n';
  }
  return out;
}

}  // namespace meshprep::io
