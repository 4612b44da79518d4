// JSON as text, the one way service/ and report/ write it: a string that is not valid UTF-8
// becomes U+FFFD instead of throwing (nlohmann's default), so no report, summary row or HTTP
// answer can end a job or a batch. Strings are made valid where they enter
// (pipeline/core/text.h); this is the last line of defence.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace meshprep::report {

inline std::string json_text(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace meshprep::report
