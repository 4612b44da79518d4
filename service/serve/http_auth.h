// Bearer-token authentication of `meshprep serve`: the token comes from a file (or the
// MESHPREP_TOKEN environment variable) and is compared in constant time, so response timing
// says nothing about how much of a guess was right.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace meshprep::service {

inline constexpr std::size_t kMinTokenLength = 16;  // shorter tokens are refused at startup

// The token: the file's first line with surrounding whitespace removed, or $MESHPREP_TOKEN when
// `token_file` is empty. Throws Error(InvalidJob) when neither gives a token of at least
// kMinTokenLength characters or the file is unreadable.
std::string load_token(const std::filesystem::path& token_file);

// Constant-time equality (time depends only on the lengths of the fixed-size digests).
bool constant_time_equal(std::string_view a, std::string_view b);

// Checks an Authorization header value ("Bearer <token>") against the token.
bool bearer_matches(std::string_view authorization_header, std::string_view token);

}  // namespace meshprep::service
