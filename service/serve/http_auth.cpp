#include "service/serve/http_auth.h"

#include "pipeline/core/error.h"
#include "service/sha256.h"

#include <cctype>
#include <cstdlib>
#include <fstream>

namespace meshprep::service {

namespace {

std::string trim(std::string s) {
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

}  // namespace

std::string load_token(const std::filesystem::path& token_file) {
  std::string token, where;
  if (!token_file.empty()) {
    where = token_file.string();
    std::ifstream in(token_file, std::ios::binary);
    if (!in) throw Error(ExitCode::InvalidJob, where, "cannot read the token file");
    std::getline(in, token);
    token = trim(token);
  } else if (const char* env = std::getenv("MESHPREP_TOKEN")) {
    where = "MESHPREP_TOKEN";
    token = trim(env);
  } else {
    throw Error(ExitCode::InvalidJob, "serve", "no token: pass --token-file or set MESHPREP_TOKEN");
  }
  if (token.size() < kMinTokenLength)
    throw Error(ExitCode::InvalidJob, where,
                "the token has " + std::to_string(token.size()) + " characters; at least " +
                    std::to_string(kMinTokenLength) + " are required (e.g. `openssl rand -hex 32`)");
  return token;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Compare digests: equal length always, so neither the loop count nor an early exit leaks.
  const std::string da = sha256_hex(a), db = sha256_hex(b);
  volatile unsigned char diff = 0;
  for (std::size_t i = 0; i < da.size(); ++i) diff = diff | static_cast<unsigned char>(da[i] ^ db[i]);
  return diff == 0;
}

bool bearer_matches(std::string_view header, std::string_view token) {
  constexpr std::string_view kScheme = "Bearer ";
  if (header.size() < kScheme.size()) return false;
  for (std::size_t i = 0; i < kScheme.size(); ++i)  // the scheme is case-insensitive (RFC 7235)
    if (std::tolower(static_cast<unsigned char>(header[i])) != std::tolower(static_cast<unsigned char>(kScheme[i])))
      return false;
  return constant_time_equal(header.substr(kScheme.size()), token);
}

}  // namespace meshprep::service
