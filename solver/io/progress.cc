#include "solver/io/progress.h"

#include <unistd.h>

#include <algorithm>
#include <string>

namespace bpmcal {

ProgressPrinter::Mode ProgressPrinter::ModeFor(std::FILE* out, bool quiet) {
  if (quiet) return Mode::kQuiet;
  return ::isatty(::fileno(out)) ? Mode::kBar : Mode::kLines;
}

std::string ProgressPrinter::Describe(const RunProgress& p) {
  char buf[160];
  if (p.steps == 0 && p.packing_max_sweeps > 0) {  // generating the agglomerate (issue 7 item 3)
    std::snprintf(buf, sizeof buf, "packing the agglomerate: %u of at most %u sweeps",
                  p.packing_sweeps, p.packing_max_sweeps);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%5.1f %%  t %.4e s  F %8.3f N  d %.4f mm  %.0f steps/s",
                100.0 * std::clamp(p.fraction, 0.0, 1.0), p.model_time_s, p.piston_force_n,
                p.displacement_m * 1e3, p.steps_per_s);
  return buf;
}

void ProgressPrinter::Report(const RunProgress& p) {
  if (mode_ == Mode::kQuiet) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const double min_gap = mode_ == Mode::kBar ? 0.2 : line_interval_s_;
  if (printed_ && since < min_gap) return;
  printed_ = true;
  last_ = now;
  if (mode_ == Mode::kLines) {
    std::fprintf(out_, "progress %s\n", Describe(p).c_str());
  } else {
    std::fprintf(out_, "\r%s %s ", ProgressBar(p.fraction, 30).c_str(), Describe(p).c_str());
    bar_open_ = true;
  }
  std::fflush(out_);
}

void ProgressPrinter::Finish() {
  if (bar_open_) std::fputc('\n', out_);
  bar_open_ = false;
}

}  // namespace bpmcal
