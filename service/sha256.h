// SHA-256 (FIPS 180-4), for job hashes: spec + input bytes + tool version identify a result.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace meshprep::service {

class Sha256 {
 public:
  Sha256();
  void update(std::string_view data);
  void update_file(const std::filesystem::path& path);  // throws Error(InvalidInput) if unreadable
  std::string hex();  // finalises; the object is spent afterwards

 private:
  void block(const unsigned char* p);
  std::array<std::uint32_t, 8> h_;
  std::array<unsigned char, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
};

std::string sha256_hex(std::string_view data);
// Hex digest of a file's bytes; throws Error(InvalidInput) if unreadable.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace meshprep::service
