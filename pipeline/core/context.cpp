#include "pipeline/core/context.h"

#include <spdlog/sinks/null_sink.h>

#include <algorithm>
#include <cmath>

namespace meshprep {

Context::Context() : logger_(std::make_shared<spdlog::logger>("meshprep", std::make_shared<spdlog::sinks::null_sink_mt>())) {}

Context::Context(std::shared_ptr<spdlog::logger> logger) : logger_(std::move(logger)) {
  if (!logger_) logger_ = std::make_shared<spdlog::logger>("meshprep", std::make_shared<spdlog::sinks::null_sink_mt>());
}

void Context::progress(std::string_view stage, double fraction) const {
  if (!progress_) return;
  const double f = range_.lo + (range_.hi - range_.lo) * std::clamp(fraction, 0.0, 1.0);
  const std::string_view name = range_.name.empty() ? stage : range_.name;
  const bool last_of_range = f >= range_.hi && last_fraction_ < range_.hi;
  if (name == last_stage_ && std::abs(f - last_fraction_) < kProgressStep && !last_of_range) return;
  last_fraction_ = f;
  last_stage_ = name;  // short names: no allocation
  progress_(name, f);
}

ProgressScope::ProgressScope(Context& ctx, double lo, double hi, std::string_view name) : ctx_(ctx), saved_(ctx.range_) {
  const double span = saved_.hi - saved_.lo;
  ctx.range_ = {saved_.lo + lo * span, saved_.lo + hi * span, saved_.name.empty() ? name : saved_.name};
  if (!name.empty()) ctx.progress(name, 0);
}

}  // namespace meshprep
