#include "pipeline/core/params.h"

#include <charconv>

namespace meshprep {

std::string format_param_number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string ParamRange::describe() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  std::string s;
  if (lo && hi)
    s = std::string(exclusive_min ? "(" : "[") + format_param_number(min) + ", " + format_param_number(max) +
        (exclusive_max ? ")" : "]");
  else if (lo)
    s = std::string(exclusive_min ? "> " : ">= ") + format_param_number(min);
  else if (hi)
    s = std::string(exclusive_max ? "< " : "<= ") + format_param_number(max);
  else
    return "must be a finite number";
  const bool interval = lo && hi;
  if (or_zero) return "must be 0 or " + std::string(interval ? "in " : "") + s;
  return "must be " + std::string(interval ? "in " : "") + s;
}

}  // namespace meshprep
