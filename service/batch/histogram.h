// A histogram of a batch's values as an inline SVG that reads without hovering: bins on round
// boundaries (Heckbert's nice numbers: 1, 2 or 5 × 10^k), several ticks on both axes, axis titles
// with the unit, the count above each bar, and a dashed line where the dashboard's flagging
// starts. The chart keeps its labels inside its own box, so charts side by side never overlap.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace meshprep::service::batch {

struct HistogramSpec {
  std::string title;                // e.g. "p95 normal deviation"
  std::string unit;                 // of the values, "" for counts
  std::vector<double> values;       // finite values
  std::optional<double> flag_at;    // values beyond it are flagged ...
  bool flag_high = true;            // ... above it (else below)
  std::string note;                 // a line under the chart, "" for none
};

// A <figure> with the caption, the SVG (or "no values") and the note.
std::string histogram_svg(const HistogramSpec& h);

// The round step (1, 2 or 5 × 10^k) nearest span / ticks (Heckbert, "Nice numbers for graph
// labels", Graphics Gems, 1990). Exposed for tests.
double nice_step(double span, int ticks);

}  // namespace meshprep::service::batch
