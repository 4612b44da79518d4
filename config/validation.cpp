#include "config/validation.h"

#include "pipeline/core/params.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace meshprep::config {

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}
}  // namespace

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(word, c);
    // A key with its unit or prefix left off ("min_angle" for "min_angle_deg") is a likely typo too.
    if (word.size() >= 4 && c.find(word) != std::string::npos) d = std::min<std::size_t>(d, 1);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

void Diagnostics::unknown_key(const std::string& pointer, const std::string& key, const std::vector<std::string>& known) {
  std::string msg = "unknown key '" + key + "'";
  const std::string guess = did_you_mean(key, known);
  if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
  else if (!known.empty()) msg += "; known keys: " + join(known);
  error(pointer, msg);
}

void Diagnostics::unknown_value(const std::string& pointer, const std::string& value, const std::vector<std::string>& known) {
  std::string msg = "unknown value '" + value + "'";
  const std::string guess = did_you_mean(value, known);
  if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
  msg += "; expected one of: " + join(known);
  error(pointer, msg);
}

std::string Diagnostics::summary() const {
  std::string out;
  for (const auto& d : items_) out += (d.pointer.empty() ? std::string("/") : d.pointer) + ": " + d.message + "\n";
  return out;
}

std::string escape_pointer(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string type_name(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return "an integer";
    case nlohmann::json::value_t::number_float: return "a number";
    default: return "a value of another type";
  }
}

std::string format_number(double v) { return format_param_number(v); }

bool read_number3(const nlohmann::json& v, const std::string& pointer, Diagnostics& diag, std::array<double, 3>& out) {
  if (!v.is_array() || v.size() != 3) {
    diag.error(pointer, "must be an array of 3 numbers, not " +
                            (v.is_array() ? "an array of " + std::to_string(v.size()) : type_name(v)));
    return false;
  }
  bool ok = true;
  for (int a = 0; a < 3; ++a) {
    const std::string at = pointer + "/" + std::to_string(a);
    if (!v[a].is_number()) diag.error(at, "must be a number, not " + type_name(v[a])), ok = false;
    else if (!std::isfinite(v[a].get<double>()))
      diag.error(at, "must be a finite number, not " + format_number(v[a].get<double>())), ok = false;
    else out[a] = v[a].get<double>();
  }
  return ok;
}

}  // namespace meshprep::config
