// One log format for bpmcal-coordinator and bpmcal-worker (docs/service.md "Logs"): one line
// per event on stderr, key=value pairs (logfmt) after a UTC timestamp, the level and the
// program, e.g.
//   ts=2026-12-15T08:30:01.123Z level=info prog=bpmcal-worker event=registered worker=n1:cpu
// Messages start with event=NAME; values with spaces are double-quoted. Header-only (spdlog).
#pragma once

#include <string>

#include "spdlog/sinks/stdout_sinks.h"
#include "spdlog/spdlog.h"

namespace bpmcal {

// The --log-level values every bpmcal program accepts.
inline bool IsLogLevel(const std::string& level) {
  return level == "debug" || level == "info" || level == "warn" || level == "error";
}

// Installs the default logger for `program` at `level` (one of IsLogLevel's; anything else
// means info). Call once at start-up, before other threads log. Not thread-safe.
inline void SetUpLogging(const std::string& program, const std::string& level) {
  // Plain (not colour) sink: the lines are for journald, kubectl logs and grep.
  auto logger = spdlog::stderr_logger_mt(program);
  spdlog::set_default_logger(logger);
  spdlog::set_level(level == "debug"   ? spdlog::level::debug
                    : level == "warn"  ? spdlog::level::warn
                    : level == "error" ? spdlog::level::err
                                       : spdlog::level::info);
  spdlog::set_pattern("ts=%Y-%m-%dT%H:%M:%S.%eZ level=%l prog=%n %v",
                      spdlog::pattern_time_type::utc);
  spdlog::flush_on(spdlog::level::info);
}

}  // namespace bpmcal
