// JSON over a stage's parameter table (pipeline/core/params.h): reads a JSON object into the
// Params struct with JSON Pointer errors and did-you-mean for unknown keys, checks the result
// with the very check the stage runs (ParamTable::violations), and writes the JSON Schema of
// the table. The table is the only declaration of a parameter, so validate, run and the schema
// shipped for editors agree.
#pragma once

#include "config/validation.h"
#include "pipeline/core/params.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace meshprep::config {

namespace param_json_detail {

template <class P>
void assign(const ParamField<P>&, double P::*m, const nlohmann::json& v, const std::string& where, P& p,
            Diagnostics& diag) {
  if (!v.is_number()) return diag.error(where, "must be a number, not " + type_name(v));
  p.*m = v.get<double>();
}

template <class P, class Int>
void assign_integer(const ParamField<P>& f, Int P::*m, const nlohmann::json& v, const std::string& where, P& p,
                    Diagnostics& diag) {
  const bool integral = v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                                  v.get<double>() == std::floor(v.get<double>()));
  if (!integral) return diag.error(where, "must be an integer, not " + type_name(v));
  const double d = v.get<double>();
  // Out of the member type's range: the table's own reason (the range lies inside the type's).
  if (d < static_cast<double>(std::numeric_limits<Int>::lowest()) || d > static_cast<double>(std::numeric_limits<Int>::max()))
    return diag.error(where, f.range.describe());
  p.*m = static_cast<Int>(d);
}
template <class P>
void assign(const ParamField<P>& f, int P::*m, const nlohmann::json& v, const std::string& where, P& p,
            Diagnostics& diag) {
  assign_integer(f, m, v, where, p, diag);
}
template <class P>
void assign(const ParamField<P>& f, std::size_t P::*m, const nlohmann::json& v, const std::string& where, P& p,
            Diagnostics& diag) {
  assign_integer(f, m, v, where, p, diag);
}
template <class P>
void assign(const ParamField<P>&, bool P::*m, const nlohmann::json& v, const std::string& where, P& p,
            Diagnostics& diag) {
  if (!v.is_boolean()) return diag.error(where, "must be true or false, not " + type_name(v));
  p.*m = v.get<bool>();
}
template <class P>
void assign(const ParamField<P>& f, std::string P::*m, const nlohmann::json& v, const std::string& where, P& p,
            Diagnostics& diag) {
  if (!v.is_string()) return diag.error(where, "must be a string, not " + type_name(v));
  const std::string s = v.get<std::string>();
  if (!f.choices.empty()) {
    bool ok = false;
    for (const auto& c : f.choices) ok = ok || c == s;
    if (!ok) return diag.unknown_value(where, s, f.choices);
  }
  p.*m = s;
}

inline void describe_range(const ParamRange& r, nlohmann::json& s) {
  nlohmann::json range = nlohmann::json::object();
  if (std::isfinite(r.min)) range[r.exclusive_min ? "exclusiveMinimum" : "minimum"] = r.min;
  if (std::isfinite(r.max)) range[r.exclusive_max ? "exclusiveMaximum" : "maximum"] = r.max;
  if (r.or_zero)
    s["anyOf"] = nlohmann::json::array({{{"const", 0}}, range});
  else
    s.update(range);
}

template <class P, class T>
void describe(const ParamField<P>& f, T P::*m, const P& defaults, nlohmann::json& s) {
  if constexpr (std::is_same_v<T, bool>) {
    s["type"] = "boolean";
  } else if constexpr (std::is_same_v<T, std::string>) {
    s["type"] = "string";
    if (!f.choices.empty()) s["enum"] = f.choices;
  } else {
    s["type"] = std::is_same_v<T, double> ? "number" : "integer";
    describe_range(f.range, s);
  }
  s["default"] = defaults.*m;
}

}  // namespace param_json_detail

// Reads the keys of `obj` that `table` knows into `params`, then checks `params` with the
// table's own check; keys in `skip` belong to the caller (e.g. "type"). Every other key is an
// error with a did-you-mean; every problem carries its JSON Pointer.
template <class P>
void read_params(const ParamTable<P>& table, const nlohmann::json& obj, const std::string& pointer, P& params,
                 Diagnostics& diag, const std::vector<std::string>& skip = {}) {
  std::vector<std::string> known;
  for (const auto& f : table.fields()) known.push_back(f.name);
  known.insert(known.end(), skip.begin(), skip.end());
  std::vector<std::string> unusable;  // keys already reported (wrong type): not checked again
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool skipped = false;
    for (const auto& s : skip) skipped = skipped || s == it.key();
    if (skipped) continue;
    const auto* field = table.find(it.key());
    const std::string where = pointer + "/" + escape_pointer(it.key());
    if (!field) {
      diag.unknown_key(where, it.key(), known);
      continue;
    }
    const std::size_t before = diag.items().size();
    std::visit([&](auto m) { param_json_detail::assign(*field, m, it.value(), where, params, diag); }, field->member);
    if (diag.items().size() != before) unusable.push_back(it.key());
  }
  for (const auto& [name, reason] : table.violations(params)) {
    bool reported = false;
    for (const auto& u : unusable) reported = reported || u == name;
    if (!reported) diag.error(pointer + "/" + escape_pointer(name), reason);
  }
}

// JSON Schema "properties" of the table, with defaults from a default-constructed P and the
// unit in the description.
template <class P>
nlohmann::json schema_properties(const ParamTable<P>& table) {
  static const P defaults{};  // static: GCC 12 -O3 otherwise warns maybe-uninitialized through the visit
  nlohmann::json props = nlohmann::json::object();
  for (const auto& f : table.fields()) {
    nlohmann::json s;
    s["description"] = f.unit.empty() ? f.doc : f.doc + " [" + f.unit + "]";
    std::visit([&](auto m) { param_json_detail::describe(f, m, defaults, s); }, f.member);
    props[f.name] = s;
  }
  return props;
}

}  // namespace meshprep::config
