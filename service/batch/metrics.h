// The numbers of a summary row that the dashboard shows, charts and checks, and the rule that
// flags a value outside the batch's usual range: the modified z-score of Iglewicz & Hoaglin
// (1993), |x − median| > 3.5 · 1.4826 · MAD. The median and the MAD (median absolute deviation)
// ignore up to half of the batch, so one absurd job cannot widen the range that should catch it
// (a mean ± 3σ rule is blinded by the very value it looks for). Only the bad side of a metric is
// flagged, and never nearer the median than a floor of its own: a batch of identical boxes has
// MAD 0, and 1e-12° of noise is not news.
#pragma once

#include "service/batch/summary.h"

#include <optional>
#include <string>
#include <vector>

namespace meshprep::service::batch {

enum class Bad { None, High, Low };  // the side of the batch's range where a value is suspicious

struct Metric {
  const char* key;                               // the summary key, e.g. "normal_deviation_p95_deg"
  const char* label;                             // column header and chart title
  const char* unit;                              // "deg", "s", "MiB", "× diagonal"; "" for counts and yes/no
  std::optional<double> (*get)(const SummaryRow&);
  const char* yes = nullptr;                     // a yes/no value (get gives 1 or 0): the words shown,
  const char* no = nullptr;                      // e.g. "closed" and "open"
  Bad bad = Bad::None;
  double floor = 0;                              // a value this near the median is never flagged (in `unit`)
  double floor_of_median = 0;                    // ... nor one within this share of |median|
  bool chart = false;                            // a histogram on the dashboard
};

// The row's metrics in the order of the dashboard's columns.
const std::vector<Metric>& row_metrics();

// "180 deg", "0.0012 × diagonal", "open": a row's value as the page shows it.
std::string format_value(const Metric& m, double value);
// The same as a number with its unit also for yes/no metrics (medians, limits: "0.5").
std::string format_amount(const Metric& m, double value);

// The usual range of one metric over a batch.
struct Fence {
  std::size_t values = 0;        // rows with a finite value
  double median = 0, mad = 0;
  double allowed = 0;            // max(3.5 · 1.4826 · MAD, floor, floor_of_median · |median|)
  bool defined = false;          // 3 values at least, and a bad side to flag
  double low() const { return median - allowed; }
  double high() const { return median + allowed; }
};

inline constexpr double kModifiedZ = 3.5;        // Iglewicz & Hoaglin's cut
inline constexpr double kMadToSigma = 1.4826;    // MAD → σ for normally spread values
inline constexpr std::size_t kMinValues = 3;     // fewer values give no fence

Fence fence_of(const std::vector<SummaryRow>& rows, const Metric& m);
// True when `value` lies beyond the fence on the metric's bad side.
bool outside(const Fence& fence, const Metric& m, double value);

// A gate's limit or value as the page shows it: a number to 6 significant digits ("10", not
// "10.0"), true/false, "no value" for null.
std::string gate_value_text(const nlohmann::json& v);

// Why a row is flagged: one of its values (metric set) or a failed gate (metric null).
struct RowFlag {
  const Metric* metric = nullptr;
  std::string why;               // the tooltip: which value, and the range or gate it broke
};

// Per row, in order: its values outside the fences (fences[i] belongs to row_metrics()[i]) and
// its failed gates.
std::vector<std::vector<RowFlag>> flag_rows(const std::vector<SummaryRow>& rows, const std::vector<Fence>& fences);

// The rule in words, for the page.
std::string outlier_rule_text();

}  // namespace meshprep::service::batch
