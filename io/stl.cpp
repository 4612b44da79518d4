// STL reader and writers. Binary STL is recognised by its size (84 + 50 n bytes), never by the
// "solid" keyword: many binary exporters start their 80-byte header with "solid". ASCII STL with
// several `solid NAME ... endsolid` blocks gives one region per solid name.
#include "pipeline/core/hash.h"
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "io/detail/formats.h"
#include "io/detail/text_scanner.h"

namespace meshprep::io {

namespace {

constexpr std::uint64_t kHeader = 84, kRecord = 50;

std::uint32_t le32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
  return v;
}

bool starts_with_solid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && (is_space(bytes[i]) || bytes[i] == '\n')) ++i;
  return bytes.substr(i, 5) == "solid";
}


[[noreturn]] void fail_non_finite(const ReadContext& ctx, std::uint64_t t, const float* f) {
  for (int k = 0; k < 9; ++k)
    if (!std::isfinite(f[k]))
      ctx.fail_byte(kHeader + kRecord * t + 12 + 4 * static_cast<std::uint64_t>(k),
                    "non-finite coordinate in triangle " + std::to_string(t));
  ctx.fail_byte(kHeader + kRecord * t, "non-finite coordinate in triangle " + std::to_string(t));
}

// Loads the 9 corner floats of record t (the stored normal is skipped, attribute bytes ignored).
inline bool load_record(const char* rec, float f[9]) {
  std::memcpy(f, rec + 12, 9 * sizeof(float));
  if constexpr (std::endian::native == std::endian::big)
    for (int k = 0; k < 9; ++k) f[k] = std::bit_cast<float>(__builtin_bswap32(std::bit_cast<std::uint32_t>(f[k])));
  bool finite = true;
  for (int k = 0; k < 9; ++k) finite &= std::isfinite(f[k]);
  return finite;
}

// Welds while parsing: float corners are hashed by their bits (-0 as +0), so only unique
// vertices are converted to double. Float -> double is exact and injective, so the result is
// identical to weld_exact on the doubles (same vertices, same first-occurrence order).
void read_stl_binary_welded(const char* data, std::uint64_t n, TriangleSoup& soup, const ReadContext& ctx) {
  const std::uint64_t corners = 3 * n;
  std::size_t cap = 16;
  while (cap < corners + corners / 4) cap <<= 1;
  std::vector<std::uint32_t> table(cap, ~0u);
  std::vector<float> unique;
  unique.reserve(static_cast<std::size_t>(corners / 2 + 3));
  const char* rec = data + kHeader;
  for (std::uint64_t t = 0; t < n; ++t, rec += kRecord) {
    float f[9];
    if (!load_record(rec, f)) fail_non_finite(ctx, t, f);
    for (int k = 0; k < 3; ++k) {
      float* c = f + 3 * k;
      for (int a = 0; a < 3; ++a) c[a] = c[a] == 0.0f ? 0.0f : c[a];
      const std::uint32_t x = std::bit_cast<std::uint32_t>(c[0]), y = std::bit_cast<std::uint32_t>(c[1]),
                          z = std::bit_cast<std::uint32_t>(c[2]);
      std::size_t slot = hash_mix64((std::uint64_t{x} << 32 | y) ^ (std::uint64_t{z} * 0x9e3779b97f4a7c15ULL)) & (cap - 1);
      for (;;) {
        std::uint32_t id = table[slot];
        if (id == ~0u) {
          id = static_cast<std::uint32_t>(unique.size() / 3);
          table[slot] = id;
          unique.insert(unique.end(), c, c + 3);
          soup.triangles[3 * t + static_cast<std::uint64_t>(k)] = id;
          break;
        }
        if (std::memcmp(&unique[3 * std::size_t{id}], c, 12) == 0) {
          soup.triangles[3 * t + static_cast<std::uint64_t>(k)] = id;
          break;
        }
        slot = (slot + 1) & (cap - 1);
      }
    }
  }
  soup.positions.assign(unique.begin(), unique.end());
  ctx.info.vertices_welded = corners - unique.size() / 3;
}

TriangleSoup read_stl_binary(std::string_view bytes, const ReadContext& ctx) {
  const std::uint64_t n = le32(bytes.data() + 80);
  if (n > ctx.options.max_triangles)
    ctx.fail_byte(80, "binary STL has " + std::to_string(n) + " triangles, more than max_triangles = " +
                          std::to_string(ctx.options.max_triangles), ExitCode::ResourceLimit);
  ctx.info.binary = true;
  TriangleSoup soup;
  soup.triangles.resize(3 * n);
  if (ctx.options.weld) {
    read_stl_binary_welded(bytes.data(), n, soup, ctx);
    finish_soup(soup, ctx, ctx.at_byte(bytes.size()), /*welded=*/true);
    return soup;
  }
  soup.positions.resize(9 * n);
  const char* rec = bytes.data() + kHeader;
  for (std::uint64_t t = 0; t < n; ++t, rec += kRecord) {
    float f[9];
    if (!load_record(rec, f)) fail_non_finite(ctx, t, f);
    std::copy(f, f + 9, soup.positions.begin() + static_cast<std::ptrdiff_t>(9 * t));
  }
  for (std::uint32_t i = 0; i < 3 * n; ++i) soup.triangles[i] = i;
  finish_soup(soup, ctx, ctx.at_byte(bytes.size()));
  return soup;
}

// Reads "vertex x y z" lines of one facet's loop.
void read_ascii_loop(TextScanner& s, SoupBuilder& b, int region) {
  std::uint32_t ids[64];
  std::size_t n = 0;
  auto fail = [&](ExitCode code, const std::string& why) { s.fail(code, why); };
  for (;;) {
    if (!s.next_content_line(0)) s.fail("file ends inside a facet (missing 'endloop')");
    const std::string_view kw = s.token();
    if (kw == "endloop") break;
    if (kw != "vertex") s.fail("expected 'vertex' or 'endloop', found '" + std::string(kw) + "'");
    if (n == 64) s.fail("facet with more than 64 vertices");
    const double x = s.read_double("x"), y = s.read_double("y"), z = s.read_double("z");
    const std::size_t id = b.soup.positions.size() / 3;
    if (id >= 0xFFFFFFFFu) s.fail(ExitCode::ResourceLimit, "more than 2^32 - 1 vertices");
    b.soup.positions.insert(b.soup.positions.end(), {x, y, z});
    ids[n++] = static_cast<std::uint32_t>(id);
  }
  b.add_polygon(ids, n, region, fail);
  if (!s.next_content_line(0) || s.token() != "endfacet") s.fail("expected 'endfacet'");
}

TriangleSoup read_stl_ascii(std::string_view bytes, const ReadContext& ctx) {
  TextScanner s(bytes, ctx.name);
  SoupBuilder b(ctx);
  // ASCII STL needs at least ~150 bytes per triangle; reserve from the data, not from guesses.
  b.soup.positions.reserve(bytes.size() / 150 * 9);
  b.soup.triangles.reserve(bytes.size() / 150 * 3);
  int solids = 0;
  while (s.next_content_line(0)) {
    const std::string_view kw = s.token();
    if (kw != "solid") s.fail("expected 'solid', found '" + std::string(kw) + "'");
    std::string name(s.rest());
    if (name.empty()) name = "patch" + std::to_string(solids);
    const int region = b.region_id(name);
    ++solids;
    bool closed = false;
    while (s.next_content_line(0)) {
      const std::string_view k = s.token();
      if (k == "endsolid") {
        closed = true;
        break;
      }
      if (k != "facet") s.fail("expected 'facet' or 'endsolid', found '" + std::string(k) + "'");
      if (!s.next_content_line(0) || s.token() != "outer" || s.token() != "loop")
        s.fail("expected 'outer loop'");
      read_ascii_loop(s, b, region);
    }
    if (!closed) s.fail("file ends inside solid '" + name + "' (missing 'endsolid'; truncated?)");
  }
  if (solids == 0) s.fail("empty ASCII STL (no 'solid')");
  finish_soup(b.soup, ctx, s.where());
  return std::move(b.soup);
}

void put_f32(std::string& out, float v) {
  const auto u = std::bit_cast<std::uint32_t>(v);
  const char b[4] = {static_cast<char>(u), static_cast<char>(u >> 8), static_cast<char>(u >> 16),
                     static_cast<char>(u >> 24)};
  out.append(b, 4);
}

std::array<double, 3> face_normal(const TriangleSoup& soup, std::size_t t) {
  const auto a = soup.vertex(soup.triangles[3 * t]), b = soup.vertex(soup.triangles[3 * t + 1]),
             c = soup.vertex(soup.triangles[3 * t + 2]);
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  std::array<double, 3> n = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (len > 0) for (double& x : n) x /= len;
  return n;
}

}  // namespace

namespace {
// A binary STL of `size` bytes whose header (in `head`) counts exactly its records.
bool binary_stl_size_matches(std::string_view head, std::uint64_t size) {
  return size >= kHeader && head.size() >= kHeader && kHeader + kRecord * std::uint64_t{le32(head.data() + 80)} == size;
}
}  // namespace

bool looks_like_binary_stl(std::string_view bytes) { return binary_stl_size_matches(bytes, bytes.size()); }

TriangleSoup read_stl(std::string_view bytes, const ReadContext& ctx) {
  const std::uint64_t size = bytes.size();
  if (looks_like_binary_stl(bytes)) return read_stl_binary(bytes, ctx);
  if (size == 0) ctx.fail_byte(0, "empty file");
  if (starts_with_solid(bytes)) {
    try {
      return read_stl_ascii(bytes, ctx);
    } catch (const Error& e) {
      // A binary file whose header starts with "solid" but whose size does not match its count
      // fails as ASCII at once; say both things so the user sees the real problem.
      const bool binary_like = std::memchr(bytes.data(), '\0', std::min<std::size_t>(size, 4096)) != nullptr;
      if (!binary_like || size < kHeader || e.code() != ExitCode::InvalidInput) throw;
      const std::uint64_t n = le32(bytes.data() + 80);
      ctx.fail_byte(80, "header starts with 'solid' but the file is not ASCII STL (" + std::string(e.what()) +
                            "), and as binary STL its triangle count " + std::to_string(n) + " needs " +
                            std::to_string(kHeader + kRecord * n) + " bytes, the file has " +
                            std::to_string(size));
    }
  }
  fail_binary_size(bytes.substr(0, kHeader), size, ctx);
}

void fail_binary_size(std::string_view head, std::uint64_t size, const ReadContext& ctx) {
  if (size < kHeader || head.size() < kHeader)
    ctx.fail_byte(size, "binary STL is cut off: " + std::to_string(size) + " bytes, a header needs 84");
  const std::uint64_t n = le32(head.data() + 80);
  ctx.fail_byte(80, "binary STL header says " + std::to_string(n) + " triangles, which needs " +
                        std::to_string(kHeader + kRecord * n) + " bytes, but the file has " +
                        std::to_string(size) + (size < kHeader + kRecord * n ? " (truncated?)" : ""));
}

void check_stl_start(std::string_view head, std::uint64_t size, const ReadContext& ctx) {
  if (binary_stl_size_matches(head, size)) return;
  if (starts_with_solid(head)) return;  // ASCII (or a binary one whose header says solid: read_stl tells)
  fail_binary_size(head, size, ctx);
}

std::string write_stl_binary(const TriangleSoup& soup) {
  std::string out;
  const std::size_t m = soup.triangle_count();
  out.reserve(kHeader + kRecord * m);
  std::string header = "meshprep binary STL";  // must not start with "solid"
  header.resize(80, ' ');
  out += header;
  const auto count = static_cast<std::uint32_t>(m);
  const char c[4] = {static_cast<char>(count), static_cast<char>(count >> 8), static_cast<char>(count >> 16),
                     static_cast<char>(count >> 24)};
  out.append(c, 4);
  for (std::size_t t = 0; t < m; ++t) {
    for (double x : face_normal(soup, t)) put_f32(out, static_cast<float>(x));
    for (int k = 0; k < 3; ++k)
      for (double x : soup.vertex(soup.triangles[3 * t + k])) put_f32(out, static_cast<float>(x));
    out.append(2, '\0');
  }
  return out;
}

std::string write_stl_ascii(const TriangleSoup& soup) {
  const std::vector<std::string> names = sanitized_region_names(soup);
  std::vector<std::vector<std::uint32_t>> by_region(names.size());
  for (std::size_t t = 0; t < soup.triangle_count(); ++t)
    by_region[static_cast<std::size_t>(soup.region(t))].push_back(static_cast<std::uint32_t>(t));
  std::string out;
  out.reserve(soup.triangle_count() * 220);
  for (std::size_t r = 0; r < names.size(); ++r) {
    if (by_region[r].empty()) continue;
    out += "solid " + names[r] + "\n";
    for (std::uint32_t t : by_region[r]) {
      out += "  facet normal";
      for (double x : face_normal(soup, t)) {
        out += ' ';
        append_double(out, x);
      }
      out += "\n    outer loop\n";
      for (int k = 0; k < 3; ++k) {
        out += "      vertex";
        for (double x : soup.vertex(soup.triangles[3 * t + k])) {
          out += ' ';
          append_double(out, x);
        }
        out += '\n';
      }
      out += "    endloop\n  endfacet\n";
    }
    out += "endsolid " + names[r] + "\n";
  }
  return out;
}

}  // namespace meshprep::io
