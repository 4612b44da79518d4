// Integer mixing for the open-addressing hash tables of welding and deduplication (the
// finaliser of MurmurHash3: every input bit affects every output bit).
#pragma once

#include <cstdint>

namespace meshprep {

inline std::uint64_t hash_mix64(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

}  // namespace meshprep
