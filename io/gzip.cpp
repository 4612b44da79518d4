// gzip streams through zlib (inflateInit2 with windowBits 15+16). Multi-member files (as made by
// `cat a.gz b.gz`) are read completely; output is capped (max_bytes, and a ratio to the input's
// size) so a zip bomb stops early.
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "io/detail/formats.h"

namespace meshprep::io {

bool looks_like_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

void check_gzip_magic(std::string_view bytes, const std::string& name) {
  if (!looks_like_gzip(bytes)) throw Error(ExitCode::InvalidInput, name + ": byte 0", "not gzip data (no gzip magic bytes 1f 8b)");
}

namespace {
struct Inflater {
  z_stream zs{};
  Inflater() {
    if (inflateInit2(&zs, 15 + 16) != Z_OK) throw Error(ExitCode::Processing, "", "zlib inflateInit2 failed");
  }
  ~Inflater() { inflateEnd(&zs); }
};
}  // namespace

std::string gunzip(std::string_view bytes, std::uint64_t max_bytes, const std::string& name, double max_ratio) {
  // The ratio cap as a byte cap (with a floor, so small files are never refused for it).
  std::uint64_t ratio_bytes = ~std::uint64_t{0};
  if (max_ratio > 0) {
    const double r = std::max(64.0 * (1 << 20), max_ratio * static_cast<double>(bytes.size()));
    if (r < static_cast<double>(max_bytes)) ratio_bytes = static_cast<std::uint64_t>(r);
  }
  const bool by_ratio = ratio_bytes < max_bytes;
  const std::uint64_t file_cap = max_bytes;
  max_bytes = std::min(max_bytes, ratio_bytes);
  check_gzip_magic(bytes, name);
  Inflater inf;
  z_stream& zs = inf.zs;
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  zs.avail_in = 0;
  std::size_t consumed = 0;  // input bytes handed to zlib so far
  std::string out;
  // Typical mesh compression ratios are 3-10x; start there and grow geometrically.
  std::size_t cap = std::min<std::uint64_t>(max_bytes + 1, std::max<std::size_t>(bytes.size() * 4, 1 << 16));
  out.resize(cap);
  std::size_t produced = 0;
  for (;;) {
    if (zs.avail_in == 0 && consumed < bytes.size()) {
      const std::size_t chunk = std::min<std::size_t>(bytes.size() - consumed, 1u << 30);
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + consumed));
      zs.avail_in = static_cast<uInt>(chunk);
      consumed += chunk;
    }
    if (produced == out.size()) {
      if (out.size() > max_bytes)
        throw Error(ExitCode::ResourceLimit, name + ": byte " + std::to_string(consumed - zs.avail_in),
                    by_ratio ? "decompresses to more than " + std::to_string(max_bytes) + " bytes, over " +
                                   std::to_string(static_cast<long long>(max_ratio)) + " times its " + std::to_string(bytes.size()) +
                                   " (a zip bomb? meshes compress 3-15 times)"
                             : "decompressed data exceeds max_file_bytes = " + std::to_string(file_cap));
      out.resize(std::min<std::uint64_t>(max_bytes + 1, out.size() * 2));
    }
    const std::size_t room = std::min<std::size_t>(out.size() - produced, 1u << 30);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = static_cast<uInt>(room);
    const int rc = inflate(&zs, Z_NO_FLUSH);
    produced += room - zs.avail_out;
    const std::size_t in_pos = consumed - zs.avail_in;
    if (rc == Z_STREAM_END) {
      // Another member may follow; zero padding after the last one is tolerated.
      std::string_view rest = bytes.substr(in_pos);
      if (rest.empty() || rest.find_first_not_of('\0') == std::string_view::npos) break;
      if (!looks_like_gzip(rest))
        throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(in_pos),
                    "trailing data after the gzip stream is not gzip");
      inflateReset(&zs);
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && zs.avail_out == 0) continue;  // needs more room: the loop grows it
    if (rc == Z_BUF_ERROR && zs.avail_in == 0 && consumed == bytes.size())
      throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(bytes.size()),
                  "gzip data is cut off (truncated file)");
    throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(in_pos),
                std::string("corrupt gzip data: ") + (zs.msg ? zs.msg : "inflate error"));
  }
  if (produced > max_bytes)
    throw Error(ExitCode::ResourceLimit, name + ": byte " + std::to_string(bytes.size()),
                "decompressed data exceeds max_file_bytes = " + std::to_string(max_bytes));
  out.resize(produced);
  return out;
}

std::string gzip(std::string_view bytes) {
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error(ExitCode::Processing, "", "zlib deflateInit2 failed");
  std::string out;
  out.resize(deflateBound(&zs, bytes.size()) + 64);
  std::size_t in_pos = 0, produced = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    const std::size_t chunk = std::min<std::size_t>(bytes.size() - in_pos, 1u << 30);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + in_pos));
    zs.avail_in = static_cast<uInt>(chunk);
    if (produced == out.size()) out.resize(out.size() * 2);
    const std::size_t room = std::min<std::size_t>(out.size() - produced, 1u << 30);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = static_cast<uInt>(room);
    const bool last = in_pos + chunk == bytes.size();
    rc = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
    in_pos += chunk - zs.avail_in;
    produced += room - zs.avail_out;
    if (rc == Z_STREAM_ERROR) {
      deflateEnd(&zs);
      throw Error(ExitCode::Processing, "", "zlib deflate failed");
    }
  }
  deflateEnd(&zs);
  out.resize(produced);
  return out;
}

}  // namespace meshprep::io
