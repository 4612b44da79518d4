// The dashboard's histograms (histogram.h).
#include "service/batch/histogram.h"

#include "report/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace meshprep::service::batch {

using report::html_escape;

namespace {

// The chart's box: the plot and its margins, which hold the tick labels and axis titles.
constexpr double kWidth = 400, kHeight = 230, kLeft = 50, kRight = 20, kTop = 16, kBottom = 48;
constexpr double kPlotW = kWidth - kLeft - kRight, kPlotH = kHeight - kTop - kBottom;
constexpr int kXTicks = 5, kYTicks = 4;

std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// A tick value with as many decimals as the step needs ("0.25", "150", "2e-07").
std::string tick_label(double x, double step) {
  if (std::abs(x) < step * 1e-9) x = 0;
  char buf[48];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (decimals > 4 || std::abs(x) >= 1e7) std::snprintf(buf, sizeof buf, "%.3g", x);
  else std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

std::string text(double x, double y, const std::string& s, const char* anchor, const char* cls = "tick") {
  return "<text class=\"" + std::string(cls) + "\" x=\"" + px(x) + "\" y=\"" + px(y) + "\" text-anchor=\"" + anchor + "\">" +
         html_escape(s) + "</text>";
}

std::string line(double x1, double y1, double x2, double y2, const char* cls) {
  return "<line class=\"" + std::string(cls) + "\" x1=\"" + px(x1) + "\" y1=\"" + px(y1) + "\" x2=\"" + px(x2) + "\" y2=\"" +
         px(y2) + "\"/>";
}

}  // namespace

double nice_step(double span, int ticks) {
  if (!(span > 0) || !std::isfinite(span)) return 1;
  const double raw = span / std::max(1, ticks);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / power;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * power;
}

std::string histogram_svg(const HistogramSpec& h) {
  const std::string axis_title = h.unit.empty() ? h.title : h.title + " (" + h.unit + ")";
  std::string out = "<figure class=\"chart\"><figcaption>" + html_escape(h.title) + " <span class=\"n\">(" +
                    std::to_string(h.values.size()) + " jobs)</span></figcaption>";
  std::string note = h.note.empty() ? "" : "<p class=\"note\">" + html_escape(h.note) + "</p>";
  if (h.values.empty()) return out + "<p class=\"none\">no values</p>" + note + "</figure>";

  // x: round ticks around the values (a single value gets a range of its own), two bins a tick.
  auto [lo, hi] = std::minmax_element(h.values.begin(), h.values.end());
  double v_lo = *lo, v_hi = *hi;
  if (v_hi == v_lo) {
    const double half = v_lo != 0 ? 0.1 * std::abs(v_lo) : 0.5;
    v_lo -= half, v_hi += half;
  }
  const double step = nice_step(v_hi - v_lo, kXTicks);
  const double x0 = std::floor(v_lo / step) * step;
  double x1 = std::ceil(v_hi / step) * step;
  if (x1 <= x0) x1 = x0 + step;
  const double bin = step / 2;
  const int bins = std::max(1, static_cast<int>(std::lround((x1 - x0) / bin)));
  std::vector<int> counts(static_cast<std::size_t>(bins), 0);
  for (double v : h.values) ++counts[static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor((v - x0) / bin)), 0, bins - 1))];
  const int peak = *std::max_element(counts.begin(), counts.end());
  const double ystep = std::max(1.0, std::round(nice_step(peak, kYTicks)));
  const double ymax = std::max(ystep, std::ceil(peak / ystep) * ystep);
  const auto X = [&](double v) { return kLeft + kPlotW * (v - x0) / (x1 - x0); };
  const auto Y = [&](double c) { return kTop + kPlotH * (1 - c / ymax); };

  out += "<svg class=\"hist\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" + px(kWidth) + "\" height=\"" + px(kHeight) +
         "\" viewBox=\"0 0 " + px(kWidth) + " " + px(kHeight) + "\" role=\"img\" aria-label=\"" + html_escape(h.title) + "\">";
  for (int i = 0; i * ystep <= ymax; ++i) {  // y ticks and grid lines
    const double c = i * ystep;
    out += line(kLeft, Y(c), kLeft + kPlotW, Y(c), c == 0 ? "axis" : "grid");
    out += text(kLeft - 6, Y(c) + 4, tick_label(c, 1), "end");
  }
  const long ticks = std::lround((x1 - x0) / step);
  for (long i = 0; i <= ticks; ++i) {  // x ticks
    const double t = x0 + static_cast<double>(i) * step;
    out += line(X(t), kTop + kPlotH, X(t), kTop + kPlotH + 5, "axis");
    out += text(X(t), kTop + kPlotH + 18, tick_label(t, step), "middle");
  }
  const double bar_w = kPlotW / bins;
  for (int b = 0; b < bins; ++b) {
    const int n = counts[static_cast<std::size_t>(b)];
    if (!n) continue;
    const double b0 = x0 + b * bin, b1 = b0 + bin;
    const bool beyond = h.flag_at && (h.flag_high ? b0 >= *h.flag_at : b1 <= *h.flag_at);
    out += "<rect class=\"" + std::string(beyond ? "bar out" : "bar") + "\" x=\"" + px(X(b0) + 1) + "\" y=\"" + px(Y(n)) +
           "\" width=\"" + px(std::max(1.0, bar_w - 2)) + "\" height=\"" + px(Y(0) - Y(n)) + "\"><title>" +
           html_escape(tick_label(b0, bin) + " to " + tick_label(b1, bin) + " " + h.unit + ": " + std::to_string(n) + " jobs") +
           "</title></rect>";
    out += text(X(b0) + bar_w / 2, Y(n) - 3, std::to_string(n), "middle", "count");
  }
  if (h.flag_at) {  // the line where the page's flagging starts, said in words under the chart
    char limit[32];
    std::snprintf(limit, sizeof limit, "%.4g", *h.flag_at);
    const std::string where = std::string(h.flag_high ? "above " : "below ") + limit + (h.unit.empty() ? "" : " " + h.unit);
    const bool drawn = *h.flag_at > x0 && *h.flag_at < x1;
    if (drawn)
      out += "<g class=\"fence\"><title>" + html_escape("flagged " + where) + "</title>" +
             line(X(*h.flag_at), kTop, X(*h.flag_at), kTop + kPlotH, "fence") + "</g>";
    note = "<p class=\"note\">" + html_escape(std::string(drawn ? "Dashed line: " : "") + "flagged " + where + ".") +
           "</p>" + note;
  }
  out += text(kLeft + kPlotW / 2, kHeight - 8, axis_title, "middle", "title");
  out += "<text class=\"title\" transform=\"translate(13 " + px(kTop + kPlotH / 2) + ") rotate(-90)\" text-anchor=\"middle\">jobs</text>";
  return out + "</svg>" + note + "</figure>";
}

}  // namespace meshprep::service::batch
