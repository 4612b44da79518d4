// A table of a Params struct's fields: name, member, range and one-line doc. The same table
// reads a JSON object into the struct (with JSON Pointer errors and did-you-mean for unknown
// keys) and writes the JSON Schema of it, so the schema shipped for editors cannot drift from
// what the parser accepts.
#pragma once

#include "config/validation.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace meshprep::config {

template <class P>
class ParamTable {
 public:
  using Member = std::variant<double P::*, int P::*, std::size_t P::*, bool P::*, std::string P::*>;

  struct Field {
    std::string name;
    Member member;
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool exclusive_min = false;
    std::vector<std::string> choices;  // for strings: allowed values (empty = any)
    std::string doc;
  };

  ParamTable& number(std::string name, double P::*m, double min, double max, std::string doc,
                     bool exclusive_min = false) {
    fields_.push_back({std::move(name), m, min, max, exclusive_min, {}, std::move(doc)});
    return *this;
  }
  ParamTable& integer(std::string name, int P::*m, double min, double max, std::string doc) {
    fields_.push_back({std::move(name), m, min, max, false, {}, std::move(doc)});
    return *this;
  }
  ParamTable& count(std::string name, std::size_t P::*m, double min, double max, std::string doc) {
    fields_.push_back({std::move(name), m, min, max, false, {}, std::move(doc)});
    return *this;
  }
  ParamTable& flag(std::string name, bool P::*m, std::string doc) {
    fields_.push_back({std::move(name), m, 0, 1, false, {}, std::move(doc)});
    return *this;
  }
  ParamTable& choice(std::string name, std::string P::*m, std::vector<std::string> choices, std::string doc) {
    fields_.push_back({std::move(name), m, 0, 0, false, std::move(choices), std::move(doc)});
    return *this;
  }

  const std::vector<Field>& fields() const { return fields_; }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& f : fields_) out.push_back(f.name);
    return out;
  }

  // Read the keys of `obj` that this table knows into `params`; keys in `skip` belong to the
  // caller (e.g. "type"). Every other key is an error with a did-you-mean.
  void read(const nlohmann::json& obj, const std::string& pointer, P& params, Diagnostics& diag,
            const std::vector<std::string>& skip = {}) const {
    std::vector<std::string> known = names();
    known.insert(known.end(), skip.begin(), skip.end());
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool skipped = false;
      for (const auto& s : skip) skipped = skipped || s == it.key();
      if (skipped) continue;
      const Field* field = find(it.key());
      const std::string where = pointer + "/" + escape_pointer(it.key());
      if (!field) {
        diag.unknown_key(where, it.key(), known);
        continue;
      }
      std::visit([&](auto m) { assign(*field, m, it.value(), where, params, diag); }, field->member);
    }
  }

  // JSON Schema "properties" for this table, with defaults from a default-constructed P.
  nlohmann::json schema_properties() const {
    static const P defaults{};  // static: GCC 12 -O3 otherwise warns maybe-uninitialized through the visit
    nlohmann::json props = nlohmann::json::object();
    for (const auto& f : fields_) {
      nlohmann::json s;
      s["description"] = f.doc;
      std::visit([&](auto m) { describe(f, m, defaults, s); }, f.member);
      props[f.name] = s;
    }
    return props;
  }

 private:
  const Field* find(const std::string& name) const {
    for (const auto& f : fields_)
      if (f.name == name) return &f;
    return nullptr;
  }

  static bool check_range(const Field& f, double v, const std::string& where, Diagnostics& diag) {
    if (f.exclusive_min && !(v > f.min)) {
      diag.error(where, "must be > " + format_number(f.min));
      return false;
    }
    if (v < f.min || v > f.max) {
      diag.error(where, "must be in [" + format_number(f.min) + ", " + format_number(f.max) + "]");
      return false;
    }
    return true;
  }

  static void assign(const Field& f, double P::*m, const nlohmann::json& v, const std::string& where, P& p,
                     Diagnostics& diag) {
    if (!v.is_number()) return diag.error(where, "must be a number, not " + type_name(v));
    const double d = v.get<double>();
    if (check_range(f, d, where, diag)) p.*m = d;
  }
  template <class Int>
  static void assign_integer(const Field& f, Int P::*m, const nlohmann::json& v, const std::string& where, P& p,
                             Diagnostics& diag) {
    if (!v.is_number_integer() && !(v.is_number_float() && v.get<double>() == static_cast<double>(static_cast<long long>(v.get<double>()))))
      return diag.error(where, "must be an integer, not " + type_name(v));
    const double d = v.get<double>();
    if (check_range(f, d, where, diag)) p.*m = static_cast<Int>(d);
  }
  static void assign(const Field& f, int P::*m, const nlohmann::json& v, const std::string& where, P& p,
                     Diagnostics& diag) {
    assign_integer(f, m, v, where, p, diag);
  }
  static void assign(const Field& f, std::size_t P::*m, const nlohmann::json& v, const std::string& where, P& p,
                     Diagnostics& diag) {
    assign_integer(f, m, v, where, p, diag);
  }
  static void assign(const Field&, bool P::*m, const nlohmann::json& v, const std::string& where, P& p,
                     Diagnostics& diag) {
    if (!v.is_boolean()) return diag.error(where, "must be true or false, not " + type_name(v));
    p.*m = v.get<bool>();
  }
  static void assign(const Field& f, std::string P::*m, const nlohmann::json& v, const std::string& where, P& p,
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

  static void describe_range(const Field& f, nlohmann::json& s) {
    if (std::isfinite(f.min)) s[f.exclusive_min ? "exclusiveMinimum" : "minimum"] = f.min;
    if (std::isfinite(f.max)) s["maximum"] = f.max;
  }
  static void describe(const Field& f, double P::*m, const P& d, nlohmann::json& s) {
    s["type"] = "number";
    s["default"] = d.*m;
    describe_range(f, s);
  }
  static void describe(const Field& f, int P::*m, const P& d, nlohmann::json& s) {
    s["type"] = "integer";
    s["default"] = d.*m;
    describe_range(f, s);
  }
  static void describe(const Field& f, std::size_t P::*m, const P& d, nlohmann::json& s) {
    s["type"] = "integer";
    s["default"] = d.*m;
    describe_range(f, s);
  }
  static void describe(const Field&, bool P::*m, const P& d, nlohmann::json& s) {
    s["type"] = "boolean";
    s["default"] = d.*m;
  }
  static void describe(const Field& f, std::string P::*m, const P& d, nlohmann::json& s) {
    s["type"] = "string";
    s["default"] = d.*m;
    if (!f.choices.empty()) s["enum"] = f.choices;
  }

  std::vector<Field> fields_;
};

}  // namespace meshprep::config
