// PLY (Turk 1994): ascii, binary_little_endian and binary_big_endian. Reads vertex x/y/z of any
// scalar type and the face list `vertex_indices`/`vertex_index` (any count and index types); a
// face int property `region`/`patch`/`label`/`face_label` becomes the region, named by
// `comment region <label> <name>` lines when present (meshprep writes them). Every other element
// and property, lists included, is skipped. Header counts are checked against the bytes left
// before anything is allocated; list lengths are checked the same way.
#include <algorithm>
#include <bit>
#include <cstring>
#include <unordered_map>

#include "io/detail/formats.h"
#include "io/detail/ply_body.h"
#include "io/detail/text_scanner.h"

namespace meshprep::io {

namespace ply {

bool parse_type(std::string_view s, Type& t) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::I8},    {"int8", Type::I8},     {"uchar", Type::U8},    {"uint8", Type::U8},
      {"short", Type::I16},  {"int16", Type::I16},   {"ushort", Type::U16},  {"uint16", Type::U16},
      {"int", Type::I32},    {"int32", Type::I32},   {"uint", Type::U32},    {"uint32", Type::U32},
      {"float", Type::F32},  {"float32", Type::F32}, {"double", Type::F64},  {"float64", Type::F64}};
  for (const auto& [n, ty] : names)
    if (s == n) {
      t = ty;
      return true;
    }
  return false;
}

namespace {

Header parse_header(TextScanner& s) {
  Header h;
  if (!s.next_line() || s.token() != "ply") s.fail("not a PLY file (first line must be 'ply')");
  bool have_format = false;
  for (;;) {
    if (!s.next_line()) s.fail("file ends inside the PLY header (no 'end_header')");
    const std::string_view kw = s.token();
    if (kw.empty() || kw == "obj_info") continue;
    if (kw == "comment") {
      // "comment region <label> <name>" names a region label.
      if (s.token() != "region") continue;
      const std::string_view label = s.token();
      std::int64_t v = 0;
      auto [ptr, ec] = std::from_chars(label.data(), label.data() + label.size(), v);
      if (ec != std::errc() || ptr != label.data() + label.size()) continue;
      h.region_comments.emplace_back(v, std::string(s.rest()));
    } else if (kw == "format") {
      const std::string_view f = s.token();
      if (f == "ascii") h.encoding = Encoding::Ascii;
      else if (f == "binary_little_endian") h.encoding = Encoding::Little;
      else if (f == "binary_big_endian") h.encoding = Encoding::Big;
      else s.fail("unknown PLY format '" + std::string(f.substr(0, 40)) + "'");
      have_format = true;
    } else if (kw == "element") {
      Element e;
      e.name = std::string(s.token());
      const std::int64_t c = s.read_int_token("element count");
      if (c < 0) s.fail("negative element count");
      e.count = static_cast<std::uint64_t>(c);
      e.line = s.line();
      h.elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (h.elements.empty()) s.fail("property before any element");
      Property p;
      std::string_view t = s.token();
      if (t == "list") {
        p.list = true;
        if (!parse_type(s.token(), p.count_type)) s.fail("unknown list count type");
        if (p.count_type == Type::F32 || p.count_type == Type::F64) s.fail("list count type must be an integer type");
        t = s.token();
      }
      if (!parse_type(t, p.type)) s.fail("unknown property type '" + std::string(t.substr(0, 40)) + "'");
      p.name = std::string(s.token());
      if (p.name.empty()) s.fail("property without a name");
      h.elements.back().props.push_back(std::move(p));
    } else if (kw == "end_header") {
      break;
    } else {
      s.fail("unknown PLY header line '" + std::string(kw.substr(0, 40)) + "'");
    }
  }
  if (!have_format) s.fail("PLY header has no 'format' line");
  return h;
}

// Smallest number of bytes one record of `e` can take in the body.
std::uint64_t min_record_bytes(const Element& e, Encoding enc) {
  std::uint64_t n = 0;
  for (const Property& p : e.props)
    n += enc == Encoding::Ascii ? 2 : size_of(p.list ? p.count_type : p.type);
  return n;
}

void check_counts(const Header& h, std::uint64_t body_bytes, const ReadContext& ctx) {
  std::uint64_t need = 0;
  for (const Element& e : h.elements) {
    if (e.name == "vertex") {
      int xyz = 0;
      for (const Property& p : e.props)
        if (!p.list && (p.name == "x" || p.name == "y" || p.name == "z")) ++xyz;
      if (xyz != 3)
        throw Error(ExitCode::InvalidInput, ctx.name + ": line " + std::to_string(e.line),
                    "element 'vertex' needs exactly one scalar x, y and z property");
    }
    const std::uint64_t rec = min_record_bytes(e, h.encoding);
    if (rec > 0 && e.count > (body_bytes + 1) / rec)
      throw Error(ExitCode::InvalidInput, ctx.name + ": line " + std::to_string(e.line),
                  "element '" + e.name + "' count " + std::to_string(e.count) + " is larger than the " +
                      std::to_string(body_bytes) + " bytes of data can hold (truncated?)");
    need += e.count * rec;
    if (need > body_bytes + 1)
      throw Error(ExitCode::InvalidInput, ctx.name + ": line " + std::to_string(e.line),
                  "element counts need at least " + std::to_string(need) + " bytes, the data has " +
                      std::to_string(body_bytes) + " (truncated?)");
  }
}

}  // namespace
}  // namespace ply

TriangleSoup read_ply(std::string_view bytes, const ReadContext& ctx) {
  if (bytes.empty()) ctx.fail_byte(0, "empty file");
  TextScanner s(bytes, ctx.name);
  const ply::Header h = ply::parse_header(s);
  const std::size_t body = std::min(bytes.size(), s.next_offset(bytes.data()));
  ply::check_counts(h, bytes.size() - body, ctx);
  ctx.info.binary = h.encoding != ply::Encoding::Ascii;
  SoupBuilder b(ctx);
  if (h.encoding == ply::Encoding::Ascii) {
    ply::AsciiSource src(s);
    ply::read_body(h, src, b, ctx);
  } else {
    ply::BinarySource src(bytes, body, h.encoding == ply::Encoding::Big, ctx);
    ply::read_body(h, src, b, ctx);
  }
  finish_soup(b.soup, ctx, ctx.at_byte(bytes.size()));
  return std::move(b.soup);
}

std::string write_ply(const TriangleSoup& soup) {
  const bool regions = !soup.face_region.empty() || !soup.region_names.empty();
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by meshprep\n";
  if (regions) {
    const std::vector<std::string> names = sanitized_region_names(soup);
    for (std::size_t r = 0; r < names.size(); ++r) out += "comment region " + std::to_string(r) + " " + names[r] + "\n";
  }
  out += "element vertex " + std::to_string(soup.vertex_count()) +
         "\nproperty double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(soup.triangle_count()) + "\nproperty list uchar int vertex_indices\n";
  if (regions) out += "property int region\n";
  out += "end_header\n";
  auto put = [&out](auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof v);
    out.append(b, sizeof v);
  };
  out.reserve(out.size() + soup.positions.size() * 8 + soup.triangle_count() * 17);
  for (double x : soup.positions) put(x);
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    out += '\3';
    for (int k = 0; k < 3; ++k) put(static_cast<std::int32_t>(soup.triangles[3 * t + static_cast<std::size_t>(k)]));
    if (regions) put(static_cast<std::int32_t>(soup.region(t)));
  }
  return out;
}

}  // namespace meshprep::io
