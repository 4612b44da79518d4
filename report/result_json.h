// A stage's Result as JSON, and the JSON Schema of it, both generated from the Result's one
// declaration of its fields (pipeline/core/results.h): the report's `stages[i].details` and
// their part of config/report.schema.json cannot drift from the struct.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace meshprep::report {

namespace result_json_detail {

template <class T>
concept HasFields = requires(const T& t) { t.fields([](const char*, const auto&, const char*, const char*) {}); };
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsSequence : std::false_type {};
template <class T, std::size_t N>
struct IsSequence<std::array<T, N>> : std::true_type {};
template <class T, class A>
struct IsSequence<std::vector<T, A>> : std::true_type {};

template <class T>
nlohmann::json value(const T& v) {
  if constexpr (HasFields<T>) {
    nlohmann::json o = nlohmann::json::object();
    v.fields([&](const char* name, const auto& x, const char*, const char*) { o[name] = value(x); });
    return o;
  } else if constexpr (IsOptional<T>::value) {
    return v ? value(*v) : nlohmann::json();
  } else if constexpr (IsSequence<T>::value) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& x : v) a.push_back(value(x));
    return a;
  } else {
    static_assert(std::is_arithmetic_v<T> || std::is_same_v<T, std::string>, "a result field of an unknown type");
    return nlohmann::json(v);
  }
}

template <class T>
nlohmann::json schema(const std::string& description) {
  nlohmann::json s = nlohmann::json::object();
  if (!description.empty()) s["description"] = description;
  if constexpr (HasFields<T>) {
    nlohmann::json props = nlohmann::json::object(), required = nlohmann::json::array();
    const T sample{};
    sample.fields([&](const char* name, const auto& x, const char* unit, const char* doc) {
      const std::string u = unit;
      props[name] = schema<std::decay_t<decltype(x)>>(u.empty() ? std::string(doc) : std::string(doc) + " [" + u + "]");
      required.push_back(name);
    });
    s["type"] = "object";
    s["properties"] = props;
    s["required"] = required;
    s["additionalProperties"] = false;
  } else if constexpr (IsOptional<T>::value) {
    nlohmann::json inner = schema<typename T::value_type>("");
    if (inner.contains("type") && inner["type"].is_string()) {
      inner["type"] = {inner["type"], "null"};
      s.update(inner);
    } else {
      s["anyOf"] = nlohmann::json::array({inner, {{"type", "null"}}});
    }
  } else if constexpr (IsSequence<T>::value) {
    s["type"] = "array";
    s["items"] = schema<typename T::value_type>("");
  } else if constexpr (std::is_same_v<T, bool>) {
    s["type"] = "boolean";
  } else if constexpr (std::is_integral_v<T>) {
    s["type"] = "integer";
    if constexpr (std::is_unsigned_v<T>) s["minimum"] = 0;
  } else if constexpr (std::is_floating_point_v<T>) {
    s["type"] = "number";
  } else {
    static_assert(std::is_same_v<T, std::string>, "a result field of an unknown type");
    s["type"] = "string";
  }
  return s;
}

}  // namespace result_json_detail

// The Result's fields as a JSON object (optional fields empty: null).
template <class R>
nlohmann::json result_json(const R& r) {
  return result_json_detail::value(r);
}

// The JSON Schema of result_json's output for R.
template <class R>
nlohmann::json result_schema(const std::string& description = "") {
  return result_json_detail::schema<R>(description);
}

// How many entries R::fields visits (a test compares it with the struct's member count).
template <class R>
std::size_t result_field_count() {
  std::size_t n = 0;
  R{}.fields([&](const char*, const auto&, const char*, const char*) { ++n; });
  return n;
}

}  // namespace meshprep::report
