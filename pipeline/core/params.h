// One declaration per parameter: a table beside each stage's Params struct lists its fields
// (JSON name, member, unit, range, one-line doc; defaults stay in the struct). The stage checks
// its Params against the table at the library boundary (check_params), and config/ reads JSON
// into the struct, reports problems with JSON Pointers and writes the JSON Schema from the same
// table, so `meshprep validate`, `meshprep run` and the schema cannot disagree. JSON-free.
//
// Lengths come in pairs `x` (input units) and `x_rel` (fraction of the bounding-box diagonal):
// the absolute value wins when it is > 0, else the relative one applies (resolve_length).
#pragma once

#include "pipeline/core/error.h"

#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace meshprep {

// The one rule of every `x` / `x_rel` pair: `absolute` when > 0, else `rel` × `diagonal`.
inline double resolve_length(double absolute, double rel, double diagonal) {
  return absolute > 0 ? absolute : rel * diagonal;
}

// The admissible values of a numeric field: [min, max] with optionally open ends, and
// optionally 0 as well (a switch-off value outside the range, as in "0 = off, else >= 1").
struct ParamRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool exclusive_min = false;
  bool exclusive_max = false;
  bool or_zero = false;

  bool contains(double v) const {
    if (std::isnan(v)) return false;
    if (or_zero && v == 0) return true;
    if (exclusive_min ? !(v > min) : !(v >= min)) return false;
    if (exclusive_max ? !(v < max) : !(v <= max)) return false;
    return std::isfinite(v);
  }
  // "must be in [0, 180)", "must be >= 0", "must be 0 or >= 1".
  std::string describe() const;
};

// Shortest round-trip form, "inf" / "-inf" for infinities (the one number format of messages).
std::string format_param_number(double v);

template <class P>
struct ParamField {
  using Member = std::variant<double P::*, int P::*, std::size_t P::*, bool P::*, std::string P::*>;
  std::string name;  // JSON key
  Member member;
  std::string unit;  // "deg", "input units", "fraction of the bbox diagonal", ... ("" = none)
  ParamRange range;
  std::vector<std::string> choices;  // strings: the allowed values (empty = any)
  std::string doc;                   // one line: meaning (the default comes from the struct)

  bool is_number() const {
    return std::holds_alternative<double P::*>(member) || std::holds_alternative<int P::*>(member) ||
           std::holds_alternative<std::size_t P::*>(member);
  }
  // The member as a number (numeric fields only).
  double number(const P& p) const {
    if (auto m = std::get_if<double P::*>(&member)) return p.**m;
    if (auto m = std::get_if<int P::*>(&member)) return static_cast<double>(p.**m);
    if (auto m = std::get_if<std::size_t P::*>(&member)) return static_cast<double>(p.**m);
    return 0;
  }
  // Empty when the field's value in `p` is admissible, else the reason.
  std::string violation(const P& p) const {
    if (is_number()) return range.contains(number(p)) ? std::string() : range.describe();
    if (auto m = std::get_if<std::string P::*>(&member); m && !choices.empty()) {
      for (const auto& c : choices)
        if (c == p.**m) return {};
      std::string all;
      for (const auto& c : choices) all += (all.empty() ? "'" : ", '") + c + "'";
      return "must be one of " + all;
    }
    return {};
  }
};

// A constraint between fields ("max_angle_deg must be >= angle_deg"), reported at `field`.
template <class P>
struct ParamRule {
  std::string field;
  std::string reason;
  std::function<bool(const P&)> holds;
};

template <class P>
class ParamTable {
 public:
  using Field = ParamField<P>;

  // Rows. `unit` and the range are part of the contract; the doc is one line without the default.
  ParamTable& number(std::string name, double P::*m, std::string unit, ParamRange range, std::string doc) {
    return add({std::move(name), m, std::move(unit), range, {}, std::move(doc)});
  }
  ParamTable& integer(std::string name, int P::*m, ParamRange range, std::string doc) {
    return add({std::move(name), m, "", range, {}, std::move(doc)});
  }
  ParamTable& count(std::string name, std::size_t P::*m, ParamRange range, std::string doc) {
    return add({std::move(name), m, "", range, {}, std::move(doc)});
  }
  ParamTable& flag(std::string name, bool P::*m, std::string doc) {
    return add({std::move(name), m, "", {}, {}, std::move(doc)});
  }
  ParamTable& choice(std::string name, std::string P::*m, std::vector<std::string> choices, std::string doc) {
    return add({std::move(name), m, "", {}, std::move(choices), std::move(doc)});
  }
  ParamTable& rule(std::string field, std::string reason, std::function<bool(const P&)> holds) {
    rules_.push_back({std::move(field), std::move(reason), std::move(holds)});
    return *this;
  }
  const std::vector<Field>& fields() const { return fields_; }
  const std::vector<ParamRule<P>>& rules() const { return rules_; }
  const Field* find(const std::string& name) const {
    for (const auto& f : fields_)
      if (f.name == name) return &f;
    return nullptr;
  }

  // Every problem of `p`: (field name, reason), fields in table order; the rules between fields
  // only when every field is admissible by itself.
  std::vector<std::pair<std::string, std::string>> violations(const P& p) const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& f : fields_)
      if (auto why = f.violation(p); !why.empty()) out.emplace_back(f.name, std::move(why));
    if (out.empty())
      for (const auto& r : rules_)
        if (!r.holds(p)) out.emplace_back(r.field, r.reason);
    return out;
  }

 private:
  ParamTable& add(Field f) {
    fields_.push_back(std::move(f));
    return *this;
  }
  std::vector<Field> fields_;
  std::vector<ParamRule<P>> rules_;
};

// The library boundary's check: throws Error(InvalidJob, "<stage>.<field>", reason) for the first
// problem the table finds in `p`.
template <class P>
void check_params(const ParamTable<P>& table, const P& p, const std::string& stage) {
  const auto problems = table.violations(p);
  if (!problems.empty()) throw Error(ExitCode::InvalidJob, stage + "." + problems.front().first, problems.front().second);
}

// Units of the tables' rows.
inline constexpr const char* kInputUnits = "input units";
inline constexpr const char* kDiagonalFraction = "fraction of the bbox diagonal";
inline constexpr const char* kDegrees = "deg";

// Ranges, to read tables at a glance: at_least(0) = [0, inf), in(0, 180) = [0, 180],
// above(0) = (0, inf), open_max(0, 180) = [0, 180).
inline ParamRange at_least(double min) { return {min}; }
inline ParamRange above(double min) { return {min, std::numeric_limits<double>::infinity(), true}; }
inline ParamRange in(double min, double max) { return {min, max}; }
inline ParamRange above_to(double min, double max) { return {min, max, true}; }
inline ParamRange open_max(double min, double max) { return {min, max, false, true}; }
inline ParamRange zero_or(ParamRange r) {
  r.or_zero = true;
  return r;
}

}  // namespace meshprep
