// Progress display for bpmcal-sim: a one-line bar redrawn in place on a terminal, plain
// periodic lines otherwise (logs, CI), nothing when quiet.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "common/base/progress_bar.h"
#include "solver/scenario/run.h"

namespace bpmcal {

class ProgressPrinter {
 public:
  enum class Mode { kBar, kLines, kQuiet };

  // `out` is borrowed (stderr in bpmcal-sim). A bar redraws at most every 0.2 s, lines print
  // at most every `line_interval_s` of wall time (the first report always prints).
  ProgressPrinter(std::FILE* out, Mode mode, double line_interval_s = 5.0)
      : out_(out), mode_(mode), line_interval_s_(line_interval_s) {}

  // kBar when `out` is a terminal (isatty), else kLines; kQuiet when quiet.
  static Mode ModeFor(std::FILE* out, bool quiet);

  // Called from RunOptions::on_progress (one thread at a time; not thread-safe).
  void Report(const RunProgress& p);

  // Ends a bar's line so later output starts on a fresh line. Idempotent.
  void Finish();

  // The text of one report, without line ending: percentage, model time (s), piston force (N),
  // displacement (mm), steps/s; while an agglomerate is packed (step 0), the packing sweeps
  // done and their limit. Exposed for tests.
  static std::string Describe(const RunProgress& p);

 private:
  std::FILE* out_;
  Mode mode_;
  double line_interval_s_;
  bool printed_ = false;
  bool bar_open_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace bpmcal
