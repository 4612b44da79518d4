// One declaration per result field: each stage's XResult lists its members once, in a member
// template `fields(v)` that calls v(name, value, unit, doc) for every member. The report's
// stage details (JSON) and their JSON Schema are generated from it (report/), so every computed
// field is reported and documented, and a test checks that fields() visits as many entries as
// the struct has members. A value is a number, bool, string, std::array / std::vector of
// numbers, std::optional of any of these (null when empty), or a struct with fields() of its own.
// JSON-free.
#pragma once

#include <optional>

namespace meshprep {

// For results that use -1 for "not measured".
inline std::optional<double> null_if_negative(double v) { return v < 0 ? std::nullopt : std::optional<double>(v); }

// For a nested result computed only on request.
template <class T>
std::optional<T> null_unless(bool present, const T& value) {
  return present ? std::optional<T>(value) : std::nullopt;
}

}  // namespace meshprep
