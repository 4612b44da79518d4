// Diagnostics for job-spec validation: every problem is collected with its JSON Pointer so a
// user sees all of them at once ("/stages/2/target_edge_length: must be > 0").
#pragma once

#include "pipeline/core/text.h"

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

namespace meshprep::config {

struct Diagnostic {
  std::string pointer;  // JSON Pointer into the job document ("" = the whole document)
  std::string message;
};

class Diagnostics {
 public:
  // Kept as valid UTF-8 (a parse error quotes the bytes it read): other bytes as \xNN.
  void error(const std::string& pointer, const std::string& message) {
    items_.push_back({escape_invalid_utf8(pointer), escape_invalid_utf8(message)});
  }
  // "unknown key 'iteratons' (did you mean 'iterations'?)"
  void unknown_key(const std::string& pointer, const std::string& key, const std::vector<std::string>& known);
  // "unknown value 'cleen' (did you mean 'clean'?); expected one of: ..."
  void unknown_value(const std::string& pointer, const std::string& value, const std::vector<std::string>& known);
  bool ok() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  std::string summary() const;  // one line per diagnostic

 private:
  std::vector<Diagnostic> items_;
};

// An array of exactly 3 finite numbers at `pointer`: the good elements are stored in `out`, every
// bad one is reported (and left as it was). Returns true when all three were good.
bool read_number3(const nlohmann::json& v, const std::string& pointer, Diagnostics& diag, std::array<double, 3>& out);

std::string escape_pointer(const std::string& key);  // RFC 6901: ~ -> ~0, / -> ~1
std::string type_name(const nlohmann::json& v);       // "a string", "an array", ...
std::string format_number(double v);                  // shortest form, "inf" for infinity
// The closest candidate by edit distance, or "" when none is close enough to be a likely typo.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace meshprep::config
