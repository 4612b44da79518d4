// OFF (Geomview Object File Format), ASCII: [ST][C][N][4][n]OFF header, counts, vertex lines,
// face lines "n i0 ... in-1 [color]". Per-vertex normals/colours/texture coordinates and face
// colours are skipped; polygons are triangulated. No regions.
#include <cmath>
#include <string>

#include "io/detail/formats.h"
#include "io/detail/text_scanner.h"

namespace meshprep::io {

namespace {

struct OffHeader {
  int dimension = 3;         // coordinates per vertex, w included ("nOFF": its own count)
  bool homogeneous = false;  // "4" prefix: a last coordinate w divides the first three
};

// Parses the keyword token; false when the token is not an OFF keyword.
bool parse_keyword(std::string_view kw, OffHeader& h, bool& ndim) {
  if (kw.size() < 3 || kw.substr(kw.size() - 3) != "OFF") return false;
  std::string_view prefix = kw.substr(0, kw.size() - 3);
  if (prefix.starts_with("ST")) prefix.remove_prefix(2);
  if (prefix.starts_with("C")) prefix.remove_prefix(1);
  if (prefix.starts_with("N")) prefix.remove_prefix(1);
  if (prefix.starts_with("4")) h.homogeneous = true, h.dimension = 4, prefix.remove_prefix(1);
  if (prefix.starts_with("n")) ndim = true, prefix.remove_prefix(1);
  return prefix.empty();
}

}  // namespace

TriangleSoup read_off(std::string_view bytes, const ReadContext& ctx) {
  if (bytes.empty()) ctx.fail_byte(0, "empty file");
  TextScanner s(bytes, ctx.name);
  if (!s.next_content_line('#')) s.fail("no OFF header (only comments or blank lines)");
  OffHeader h;
  bool ndim = false;
  // A header keyword ends in OFF ("4OFF" starts with a digit); a first line of numbers is the counts.
  const std::string_view first = s.peek_token();
  const bool keyword = first.size() >= 3 && first.substr(first.size() - 3) == "OFF";
  if (keyword || (!s.peek('-') && !(s.peek('0') || s.peek('1') || s.peek('2') || s.peek('3') || s.peek('4') ||
                                     s.peek('5') || s.peek('6') || s.peek('7') || s.peek('8') || s.peek('9')))) {
    const std::string_view kw = s.token();
    if (!parse_keyword(kw, h, ndim)) s.fail("expected an OFF header keyword, found '" + std::string(kw.substr(0, 40)) + "'");
    if (!s.at_eol() && s.peek('B')) s.fail("binary OFF is not supported");
    if (ndim) {
      if (s.at_eol() && !s.next_content_line('#')) s.fail("missing dimension of nOFF");
      const std::int64_t d = s.read_int_token("dimension");
      if (d < 3 || d > 16) s.fail("nOFF dimension " + std::to_string(d) + " not supported (3..16)");
      h.dimension = static_cast<int>(d) + (h.homogeneous ? 1 : 0);
    }
    if (s.at_eol() && !s.next_content_line('#')) s.fail("missing vertex and face counts");
  }
  const std::int64_t nv = s.read_int_token("vertex count");
  const std::int64_t nf = s.read_int_token("face count");
  if (nv < 0 || nf < 0) s.fail("negative vertex or face count");
  s.skip_line();  // edge count, unused
  // Each vertex line needs >= 6 bytes ("0 0 0\n"), each face >= 8 ("3 0 1 2\n"): a header that
  // promises more than the data can hold is rejected before anything is allocated.
  const std::uint64_t left = bytes.size() - std::min(bytes.size(), s.next_offset(bytes.data()));
  if (nv > (std::int64_t{1} << 40) || nf > (std::int64_t{1} << 40) ||
      static_cast<std::uint64_t>(nv) * 6 + static_cast<std::uint64_t>(nf) * 8 > left + 2)
    s.fail("header counts (" + std::to_string(nv) + " vertices, " + std::to_string(nf) +
           " faces) are larger than the remaining " + std::to_string(left) + " bytes can hold (truncated?)");
  if (static_cast<std::uint64_t>(nf) > ctx.options.max_triangles)
    s.fail(ExitCode::ResourceLimit, "header says " + std::to_string(nf) + " faces, more than max_triangles = " +
                                        std::to_string(ctx.options.max_triangles));
  if (nv >= 0xFFFFFFFF) s.fail(ExitCode::ResourceLimit, "more than 2^32 - 1 vertices");
  SoupBuilder b(ctx);
  b.soup.positions.resize(3 * static_cast<std::size_t>(nv));
  b.soup.triangles.reserve(3 * static_cast<std::size_t>(nf));
  for (std::int64_t i = 0; i < nv; ++i) {
    if (!s.next_content_line('#')) s.fail("file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    double c[4] = {0, 0, 0, 1};  // the first three coordinates (a higher nOFF space is projected) and w
    for (int k = 0; k < h.dimension; ++k) {
      const double x = s.read_double("vertex coordinate");
      if (h.homogeneous && k == h.dimension - 1) c[3] = x;
      else if (k < 3) c[k] = x;
    }
    if (h.homogeneous && c[3] != 1) {  // (x, y, z, ..., w) is the point (x/w, y/w, z/w)
      if (c[3] == 0) s.fail("homogeneous vertex with w = 0 (a point at infinity)");
      c[0] /= c[3], c[1] /= c[3], c[2] /= c[3];
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
        s.fail("homogeneous vertex whose w is too close to 0: its point is not finite");
    }
    for (int k = 0; k < 3; ++k) b.soup.positions[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(k)] = c[k];
    s.skip_line();  // normals, colours, texture coordinates
  }
  std::vector<std::uint32_t> ids;
  auto fail = [&](ExitCode code, const std::string& why) { s.fail(code, why); };
  for (std::int64_t f = 0; f < nf; ++f) {
    if (!s.next_content_line('#')) s.fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    const std::int64_t n = s.read_int_token("face corner count");
    if (n < 3 || n > (1 << 16)) s.fail("face with " + std::to_string(n) + " corners (expected 3..65536)");
    ids.resize(static_cast<std::size_t>(n));
    for (std::int64_t k = 0; k < n; ++k) {
      const std::int64_t idx = s.read_int_token("face vertex index");
      if (idx < 0 || idx >= nv)
        s.fail("face vertex index " + std::to_string(idx) + " out of range [0, " + std::to_string(nv) + ")");
      ids[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(idx);
    }
    s.skip_line();  // face colour
    b.add_polygon(ids.data(), ids.size(), -1, fail);
  }
  finish_soup(b.soup, ctx, s.where());
  return std::move(b.soup);
}

std::string write_off(const TriangleSoup& soup) {
  std::string out = "OFF\n";
  append_uint(out, soup.vertex_count());
  out += ' ';
  append_uint(out, soup.triangle_count());
  out += " 0\n";
  out.reserve(soup.vertex_count() * 64 + soup.triangle_count() * 24);
  for (std::size_t i = 0; i < soup.vertex_count(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_double(out, soup.positions[3 * i + static_cast<std::size_t>(k)]);
    }
    out += '\n';
  }
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    out += '3';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_uint(out, soup.triangles[3 * t + static_cast<std::size_t>(k)]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace meshprep::io
