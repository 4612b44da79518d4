// PLY body reading, shared by the ASCII and binary encodings: a Source reads typed scalars with
// bounds checks and reports errors at its place (line or byte); read_body walks the elements.
#pragma once

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "io/detail/formats.h"
#include "io/detail/text_scanner.h"

namespace meshprep::io::ply {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };
enum class Encoding { Ascii, Little, Big };

inline std::size_t size_of(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 1;
}
inline bool is_float(Type t) { return t == Type::F32 || t == Type::F64; }
bool parse_type(std::string_view s, Type& t);

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type count_type = Type::U8;
};
struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  std::size_t line = 0;  // header line, for messages
};
struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::vector<std::pair<std::int64_t, std::string>> region_comments;  // label, name
};

class BinarySource {
 public:
  BinarySource(std::string_view bytes, std::size_t offset, bool big, const ReadContext& ctx)
      : base_(bytes.data()), p_(bytes.data() + offset), end_(bytes.data() + bytes.size()), swap_(big != (std::endian::native == std::endian::big)), ctx_(ctx) {}

  double real(Type t) {
    switch (t) {
      case Type::I8: return get<std::int8_t>();
      case Type::U8: return get<std::uint8_t>();
      case Type::I16: return get<std::int16_t>();
      case Type::U16: return get<std::uint16_t>();
      case Type::I32: return get<std::int32_t>();
      case Type::U32: return get<std::uint32_t>();
      case Type::F32: return get<float>();
      case Type::F64: return get<double>();
    }
    return 0;
  }
  std::int64_t integer(Type t) {
    if (is_float(t)) {
      const double v = real(t);
      if (!(std::fabs(v) < 9e15) || v != std::floor(v)) fail("non-integer value where an integer is required");
      return static_cast<std::int64_t>(v);
    }
    return static_cast<std::int64_t>(real(t));
  }
  void skip(Type t, std::uint64_t n = 1) {
    const std::uint64_t bytes = n * size_of(t);
    if (bytes > remaining()) fail("data ends inside a record (truncated?)");
    p_ += bytes;
  }
  std::uint64_t remaining() const { return static_cast<std::uint64_t>(end_ - p_); }
  std::uint64_t min_item_bytes(Type t) const { return size_of(t); }
  [[noreturn]] void fail(const std::string& reason, ExitCode code = ExitCode::InvalidInput) const {
    ctx_.fail_byte(static_cast<std::uint64_t>(p_ - base_), reason, code);
  }

 private:
  template <class T>
  T get() {
    if (sizeof(T) > remaining()) fail("data ends inside a record (truncated?)");
    unsigned char b[sizeof(T)];
    std::memcpy(b, p_, sizeof(T));
    if (swap_) std::reverse(b, b + sizeof(T));
    p_ += sizeof(T);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  const char* base_;
  const char* p_;
  const char* end_;
  bool swap_;
  const ReadContext& ctx_;
};

class AsciiSource {
 public:
  explicit AsciiSource(TextScanner& s) : s_(s) {}
  double real(Type) {
    next();
    return s_.read_double("property value");
  }
  std::int64_t integer(Type t) {
    next();
    if (is_float(t)) {
      const double v = s_.read_double("property value");
      if (!(std::fabs(v) < 9e15) || v != std::floor(v)) fail("non-integer value where an integer is required");
      return static_cast<std::int64_t>(v);
    }
    return s_.read_int_token("integer property");
  }
  void skip(Type, std::uint64_t n = 1) {
    for (std::uint64_t i = 0; i < n; ++i) {
      next();
      s_.token();
    }
  }
  std::uint64_t remaining() const { return s_.remaining_bytes(); }
  std::uint64_t min_item_bytes(Type) const { return 2; }
  [[noreturn]] void fail(const std::string& reason, ExitCode code = ExitCode::InvalidInput) const {
    s_.fail(code, reason);
  }

 private:
  void next() {  // values may continue on the next line
    while (s_.at_eol())
      if (!s_.next_line()) s_.fail("data ends inside a record (truncated?)");
  }
  TextScanner& s_;
};

// Region labels become dense region ids; labels named in comments come first, in comment order.
class RegionLabels {
 public:
  RegionLabels(const Header& h, SoupBuilder& b) : b_(b) {
    for (const auto& [label, name] : h.region_comments)
      if (!map_.count(label)) map_[label] = b_.region_id(name.empty() ? "region" + std::to_string(label) : name);
  }
  int id(std::int64_t label) {
    if (label == last_label_) return last_id_;
    auto it = map_.find(label);
    const int id = it != map_.end() ? it->second : (map_[label] = b_.region_id("region" + std::to_string(label)));
    last_label_ = label;
    last_id_ = id;
    return id;
  }

 private:
  SoupBuilder& b_;
  std::unordered_map<std::int64_t, int> map_;
  std::int64_t last_label_ = INT64_MIN;
  int last_id_ = 0;
};

template <class Src>
std::uint64_t list_count(Src& src, const Property& p) {
  const std::int64_t c = src.integer(p.count_type);
  if (c < 0) src.fail("negative list length " + std::to_string(c));
  const auto n = static_cast<std::uint64_t>(c);
  if (n > src.remaining() / src.min_item_bytes(p.type) + 1)
    src.fail("list length " + std::to_string(n) + " is larger than the remaining data (" +
             std::to_string(src.remaining()) + " bytes)");
  return n;
}

template <class Src>
void read_vertices(const Element& e, Src& src, SoupBuilder& b) {
  int slot[64];
  const std::size_t np = e.props.size();
  if (np > 64) src.fail("vertex element with more than 64 properties");
  for (std::size_t i = 0; i < np; ++i) {
    const std::string& n = e.props[i].name;
    slot[i] = e.props[i].list ? -1 : n == "x" ? 0 : n == "y" ? 1 : n == "z" ? 2 : -1;
  }
  double* out = b.soup.positions.data();
  for (std::uint64_t v = 0; v < e.count; ++v, out += 3) {
    for (std::size_t i = 0; i < np; ++i) {
      const Property& p = e.props[i];
      if (slot[i] >= 0) {
        const double x = src.real(p.type);
        if (!std::isfinite(x)) src.fail("non-finite coordinate " + p.name + " of vertex " + std::to_string(v));
        out[slot[i]] = x;
      } else if (p.list) {
        src.skip(p.type, list_count(src, p));
      } else {
        src.skip(p.type);
      }
    }
  }
}

template <class Src>
void read_faces(const Header& h, const Element& e, Src& src, SoupBuilder& b, std::uint64_t nv) {
  int list_prop = -1, region_prop = -1;
  for (std::size_t i = 0; i < e.props.size(); ++i) {
    const std::string& n = e.props[i].name;
    if (e.props[i].list && list_prop < 0 && (n == "vertex_indices" || n == "vertex_index")) list_prop = static_cast<int>(i);
    if (!e.props[i].list && region_prop < 0 && (n == "region" || n == "patch" || n == "label" || n == "face_label"))
      region_prop = static_cast<int>(i);
  }
  if (list_prop < 0) src.fail("face element has no 'vertex_indices' list");
  RegionLabels labels(h, b);
  std::vector<std::uint32_t> ids;
  auto fail = [&](ExitCode code, const std::string& why) { src.fail(why, code); };
  for (std::uint64_t f = 0; f < e.count; ++f) {
    int region = region_prop >= 0 ? 0 : -1;
    ids.clear();
    for (std::size_t i = 0; i < e.props.size(); ++i) {
      const Property& p = e.props[i];
      if (static_cast<int>(i) == list_prop) {
        const std::uint64_t n = list_count(src, p);
        if (n > (1u << 16)) src.fail("face with " + std::to_string(n) + " corners (at most 65536)");
        for (std::uint64_t k = 0; k < n; ++k) {
          const std::int64_t idx = src.integer(p.type);
          if (idx < 0 || static_cast<std::uint64_t>(idx) >= nv)
            src.fail("face " + std::to_string(f) + " vertex index " + std::to_string(idx) + " out of range [0, " +
                     std::to_string(nv) + ")");
          ids.push_back(static_cast<std::uint32_t>(idx));
        }
      } else if (static_cast<int>(i) == region_prop) {
        region = labels.id(src.integer(p.type));
      } else if (p.list) {
        src.skip(p.type, list_count(src, p));
      } else {
        src.skip(p.type);
      }
    }
    b.add_polygon(ids.data(), ids.size(), region, fail);
  }
}

template <class Src>
void read_body(const Header& h, Src& src, SoupBuilder& b, const ReadContext& ctx) {
  std::uint64_t nv = 0;
  const Element* vertex = nullptr;
  for (const Element& e : h.elements)
    if (e.name == "vertex" && !vertex) vertex = &e, nv = e.count;
  if (nv >= 0xFFFFFFFFu) ctx.fail_byte(0, "more than 2^32 - 1 vertices", ExitCode::ResourceLimit);
  b.soup.positions.assign(3 * nv, 0.0);  // nv was checked against the data size
  bool faces_seen = false;
  for (const Element& e : h.elements) {
    if (&e == vertex) {
      read_vertices(e, src, b);
    } else if (e.name == "face" && !faces_seen) {
      faces_seen = true;
      if (e.count > ctx.options.max_triangles)
        ctx.fail_byte(0, "header says " + std::to_string(e.count) + " faces, more than max_triangles = " +
                             std::to_string(ctx.options.max_triangles), ExitCode::ResourceLimit);
      b.soup.triangles.reserve(3 * e.count);
      read_faces(h, e, src, b, nv);
    } else if (!e.props.empty()) {  // an element without properties takes no bytes
      for (std::uint64_t r = 0; r < e.count; ++r)
        for (const Property& p : e.props) p.list ? src.skip(p.type, list_count(src, p)) : src.skip(p.type);
    }
  }
  // A region property only on some faces cannot happen (it is per element), but an absent one
  // must leave the soup without regions.
  if (b.soup.region_names.empty()) b.soup.face_region.clear();
}

}  // namespace meshprep::io::ply
