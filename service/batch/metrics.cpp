// The dashboard's metrics and the outlier rule (metrics.h).
#include "service/batch/metrics.h"

#include "report/json_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace meshprep::service::batch {

namespace {

template <class T>
std::optional<double> as_double(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

std::string number(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

double median_of(std::vector<double>& v) {
  const std::size_t n = v.size(), mid = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (n % 2) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
}

}  // namespace

const std::vector<Metric>& row_metrics() {
  using R = const SummaryRow&;
  static const std::vector<Metric> metrics = {
      // Skipped jobs keep the time and memory of the run that made their result.
      {"wall_s", "wall time", "s", [](R r) { return r.wall_s > 0 ? std::optional<double>(r.wall_s) : std::nullopt; },
       nullptr, nullptr, Bad::High, 1, 1, true},
      {"max_rss_mb", "peak memory", "MiB",
       [](R r) { return r.max_rss_mb > 0 ? std::optional<double>(r.max_rss_mb) : std::nullopt; }, nullptr, nullptr, Bad::High,
       256, 1, true},
      {"faces_in", "faces in", "", [](R r) { return as_double(r.faces_in); }},
      {"faces_out", "faces out", "", [](R r) { return as_double(r.faces_out); }, nullptr, nullptr, Bad::None, 0, 0, true},
      {"normal_deviation_p95_deg", "p95 normal deviation", "deg", [](R r) { return r.normal_deviation_p95_deg; }, nullptr,
       nullptr, Bad::High, 1, 0, true},
      {"min_angle_deg", "min angle", "deg", [](R r) { return r.min_angle_deg; }, nullptr, nullptr, Bad::Low, 1, 0, true},
      {"hausdorff_rel", "Hausdorff distance", "× diagonal", [](R r) { return r.hausdorff_rel; }, nullptr, nullptr, Bad::High,
       1e-3, 0, true},
      {"closed", "closed", "", [](R r) { return as_double(r.closed); }, "closed", "open", Bad::Low, 0.5},
      {"manifold", "manifold", "", [](R r) { return as_double(r.manifold); }, "manifold", "non-manifold", Bad::Low, 0.5},
      {"nonmanifold_edges", "non-manifold edges", "", [](R r) { return as_double(r.nonmanifold_edges); }, nullptr, nullptr,
       Bad::High, 0.5},
      {"self_intersecting_pairs", "self-intersecting pairs", "", [](R r) { return as_double(r.self_intersecting_pairs); },
       nullptr, nullptr, Bad::High, 0.5},
  };
  return metrics;
}

std::string format_value(const Metric& m, double value) {
  if (m.yes) return value != 0 ? m.yes : m.no;
  return format_amount(m, value);
}

std::string gate_value_text(const nlohmann::json& v) {
  if (v.is_null()) return "no value";
  if (v.is_number()) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  return report::json_text(v);
}

std::string format_amount(const Metric& m, double value) { return *m.unit ? number(value) + " " + m.unit : number(value); }

Fence fence_of(const std::vector<SummaryRow>& rows, const Metric& m) {
  Fence f;
  std::vector<double> v;
  for (const auto& r : rows)
    if (const auto x = m.get(r); x && std::isfinite(*x)) v.push_back(*x);
  f.values = v.size();
  if (v.empty()) return f;
  f.median = median_of(v);
  for (double& x : v) x = std::abs(x - f.median);
  f.mad = median_of(v);
  f.allowed = std::max({kModifiedZ * kMadToSigma * f.mad, m.floor, m.floor_of_median * std::abs(f.median)});
  f.defined = m.bad != Bad::None && f.values >= kMinValues;
  return f;
}

bool outside(const Fence& f, const Metric& m, double value) {
  if (!f.defined || !std::isfinite(value)) return false;
  return m.bad == Bad::High ? value > f.high() : value < f.low();
}

std::vector<std::vector<RowFlag>> flag_rows(const std::vector<SummaryRow>& rows, const std::vector<Fence>& fences) {
  const auto& metrics = row_metrics();
  std::vector<std::vector<RowFlag>> flags(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SummaryRow& r = rows[i];
    for (std::size_t k = 0; k < metrics.size(); ++k) {
      const Metric& m = metrics[k];
      const Fence& f = fences[k];
      const auto x = m.get(r);
      if (!x || !outside(f, m, *x)) continue;
      const bool high = m.bad == Bad::High;
      if (m.yes) {
        flags[i].push_back({&m, format_value(m, *x) + ", while most of the batch is " + format_value(m, f.median)});
        continue;
      }
      flags[i].push_back({&m, std::string(m.label) + " " + format_value(m, *x) + " is " + (high ? "above" : "below") +
                                  " the batch's usual range: median " + format_amount(m, f.median) + ", flagged " +
                                  (high ? "above " : "below ") + format_amount(m, high ? f.high() : f.low())});
    }
    bool gate_named = false;
    for (const auto& g : r.gates)
      if (g.passed && !*g.passed) {
        gate_named = true;
        flags[i].push_back({nullptr, "gate " + g.name + " failed: " + gate_value_text(g.value) + " is not " + g.comparison +
                                         " " + gate_value_text(g.limit)});
      }
    if (!gate_named && (r.status == "gates_failed" || r.result_status == "gates_failed"))
      flags[i].push_back({nullptr, r.error.empty() ? std::string("gates failed") : r.error});
  }
  return flags;
}

std::string outlier_rule_text() {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "A value is flagged when it lies on its metric's bad side of the batch median by more than %.1f × %.4f × MAD "
                "(the modified z-score of Iglewicz & Hoaglin: %.1f standard deviations for normally spread values, "
                "computed from the median absolute deviation so that the outliers themselves do not widen the range) "
                "and by more than the metric's floor. A metric needs %zu jobs with a value to be checked. A row is also "
                "flagged when one of its gates failed.",
                kModifiedZ, kMadToSigma, kModifiedZ, kMinValues);
  return buf;
}

}  // namespace meshprep::service::batch
