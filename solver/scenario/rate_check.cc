#include "solver/scenario/rate_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "solver/scenario/quasistatic.h"
#include "solver/scenario/run.h"

namespace bpmcal {

double RSquared(const std::vector<double>& ref_x, const std::vector<double>& ref_y,
                const std::vector<double>& x, const std::vector<double>& y) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (ref_x.size() != ref_y.size() || x.size() != y.size() || x.size() < 2) return nan;
  const double lo = std::max(ref_x.front(), x.front());
  const double hi = std::min(ref_x.back(), x.back());
  std::vector<std::pair<double, double>> pairs;  // (reference, interpolated other)
  std::size_t k = 0;
  for (std::size_t i = 0; i < ref_x.size(); ++i) {
    const double t = ref_x[i];
    if (t < lo || t > hi) continue;
    while (k + 2 < x.size() && x[k + 1] < t) ++k;
    const double span = x[k + 1] - x[k];
    const double w = span > 0.0 ? std::clamp((t - x[k]) / span, 0.0, 1.0) : 0.0;
    pairs.emplace_back(ref_y[i], y[k] + w * (y[k + 1] - y[k]));
  }
  if (pairs.size() < 2) return nan;
  double mean = 0.0;
  for (const auto& p : pairs) mean += p.first;
  mean /= static_cast<double>(pairs.size());
  double ss_res = 0.0, ss_tot = 0.0;
  for (const auto& [a, b] : pairs) {
    ss_res += (a - b) * (a - b);
    ss_tot += (a - mean) * (a - mean);
  }
  return ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : nan;
}

absl::StatusOr<RateCheckReport> RunRateCheck(const v1::SimulationSpec& spec,
                                             const RateCheckOptions& options) {
  if (!spec.scenario().has_compaction()) {
    return absl::InvalidArgumentError("scenario: rate-check needs a compaction");
  }
  if (options.factors.empty()) return absl::InvalidArgumentError("rate-check: no factor given");
  for (double f : options.factors) {
    if (!(f > 0.0) || !std::isfinite(f)) {
      return absl::InvalidArgumentError("rate-check: each factor must be > 0");
    }
  }
  if (!(options.prefix_fraction > 0.0 && options.prefix_fraction <= 1.0)) {
    return absl::InvalidArgumentError("rate-check: the prefix fraction must be in (0, 1]");
  }
  RateCheckReport report;
  report.prefix_fraction = options.prefix_fraction;
  report.max_r2_loss = options.max_r2_loss;
  report.experimental_velocity_m_s = spec.scenario().compaction().piston_velocity_m_s();
  std::vector<double> factors = options.factors;
  std::sort(factors.begin(), factors.end());
  factors.erase(std::unique(factors.begin(), factors.end()), factors.end());
  v1::SimulationSpec base = spec;
  base.mutable_scenario()->clear_speed_up();
  if (options.prefix_fraction < 1.0) base = WithStopFraction(base, options.prefix_fraction);
  RunOptions run_options;
  run_options.threads = options.threads;
  run_options.cancelled = options.cancelled;
  std::vector<double> ref_x, ref_y;
  for (double f : factors) {
    absl::StatusOr<v1::SimulationResult> r = RunSimulation(WithSpeedFactor(base, f), run_options);
    if (!r.ok()) {
      return absl::Status(r.status().code(),
                          absl::StrCat("factor ", f, ": ", r.status().message()));
    }
    r->mutable_facts()->mutable_speed_up()->set_factor(f);
    r->mutable_facts()->mutable_speed_up()->set_experimental_velocity_m_s(
        report.experimental_velocity_m_s);
    std::vector<double> x, y;
    for (const v1::CurvePoint& p : r->curve()) {
      x.push_back(p.displacement_m());
      y.push_back(p.piston_force_n());
    }
    RateCheckRun run;
    run.factor = f;
    if (ref_x.empty()) {
      ref_x = x;
      ref_y = y;
      run.r2 = 1.0;
    } else {
      run.r2 = RSquared(ref_x, ref_y, x, y);
    }
    run.within = std::isfinite(run.r2) && 1.0 - run.r2 <= options.max_r2_loss;
    run.result = *std::move(r);
    report.runs.push_back(std::move(run));
  }
  report.largest_factor = report.runs.front().factor;
  for (const RateCheckRun& run : report.runs) {
    if (!run.within) break;
    report.largest_factor = run.factor;
  }
  return report;
}

std::string FormatRateCheck(const RateCheckReport& report) {
  std::string out = absl::StrFormat(
      "rate-check: experimental piston speed %.6g m/s; %s\n", report.experimental_velocity_m_s,
      report.prefix_fraction < 1.0
          ? absl::StrFormat("every run covers only the first %.3g of the stop rules (a prefix of "
                            "the curve)",
                            report.prefix_fraction)
          : std::string("every run covers the whole stop rules"));
  absl::StrAppendFormat(&out, "%10s %12s %10s %12s %12s %10s %10s %10s  %s\n", "factor", "v_piston",
                        "steps", "displacement", "R2", "1-R2", "I_max", "Ekin/Eel", "verdict");
  for (const RateCheckRun& run : report.runs) {
    const v1::SimulationResult& r = run.result;
    const double disp = r.curve_size() ? r.curve(r.curve_size() - 1).displacement_m() : 0.0;
    absl::StrAppendFormat(&out, "%10g %12.6g %10d %12.6g %12.8f %10.3g %10.3g %10.3g  %s\n",
                          run.factor, run.factor * report.experimental_velocity_m_s,
                          r.facts().steps(), disp, run.r2, 1.0 - run.r2,
                          r.quasi_static().inertial_number_max(),
                          r.quasi_static().kinetic_elastic_ratio_max(),
                          run.factor == report.runs.front().factor ? "reference"
                          : run.within                             ? "within"
                                                                   : "OUTSIDE");
  }
  absl::StrAppendFormat(&out,
                        "largest factor within an R2 loss of %.3g of the slowest run: %g "
                        "(piston %.6g m/s)\n",
                        report.max_r2_loss, report.largest_factor,
                        report.largest_factor * report.experimental_velocity_m_s);
  return out;
}

}  // namespace bpmcal
