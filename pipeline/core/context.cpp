#include "pipeline/core/context.h"

#include <spdlog/sinks/null_sink.h>

namespace meshprep {

Context::Context() : logger_(std::make_shared<spdlog::logger>("meshprep", std::make_shared<spdlog::sinks::null_sink_mt>())) {}

Context::Context(std::shared_ptr<spdlog::logger> logger) : logger_(std::move(logger)) {
  if (!logger_) logger_ = std::make_shared<spdlog::logger>("meshprep", std::make_shared<spdlog::sinks::null_sink_mt>());
}

}  // namespace meshprep
