#include "server/campaign/objective.h"

#include <algorithm>
#include <cmath>

namespace bpmcal::server::campaign {

double Interpolate(const Curve& c, double x) {
  const size_t n = c.x.size();
  if (x <= c.x.front()) return c.y.front();
  if (x >= c.x.back()) return c.y.back();
  // First point with x_i > x; x lies in [x_{i-1}, x_i).
  const size_t i = std::upper_bound(c.x.begin(), c.x.end(), x) - c.x.begin();
  if (i >= n) return c.y.back();
  const double x0 = c.x[i - 1], x1 = c.x[i];
  if (x1 == x0) return c.y[i];
  const double t = (x - x0) / (x1 - x0);
  return c.y[i - 1] + t * (c.y[i] - c.y[i - 1]);
}

Curve SimulatedCurve(const v1::SimulationResult& result, v1::ExperimentKind kind) {
  Curve c;
  c.x.reserve(result.curve_size());
  c.y.reserve(result.curve_size());
  for (const v1::CurvePoint& p : result.curve()) {
    if (kind == v1::EXPERIMENT_KIND_BED) {
      c.x.push_back(p.strain());
      c.y.push_back(p.stress_pa());
    } else {
      c.x.push_back(p.displacement_m());
      c.y.push_back(p.piston_force_n());
    }
  }
  return c;
}

v1::SimulatedCurve AverageOnGrid(const std::vector<Curve>& replicates,
                                 const std::vector<double>& x) {
  v1::SimulatedCurve out;
  const double n = static_cast<double>(replicates.size());
  for (double xk : x) {
    double sum = 0, sum2 = 0;
    for (const Curve& c : replicates) {
      const double y = Interpolate(c, xk);
      sum += y;
      sum2 += y * y;
    }
    const double mean = sum / n;
    out.add_x(xk);
    out.add_mean(mean);
    out.add_std(std::sqrt(std::max(0.0, sum2 / n - mean * mean)));
  }
  return out;
}

absl::StatusOr<double> RSquared(const std::vector<double>& y, const std::vector<double>& s) {
  if (y.empty() || y.size() != s.size()) {
    return absl::InvalidArgumentError(
        "R²: experimental and simulated points must match and be non-empty");
  }
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double ss_res = 0, ss_tot = 0;
  for (size_t k = 0; k < y.size(); ++k) {
    ss_res += (y[k] - s[k]) * (y[k] - s[k]);
    ss_tot += (y[k] - mean) * (y[k] - mean);
  }
  if (!(ss_tot > 0)) return absl::InvalidArgumentError("R²: experimental curve has no variance");
  return 1.0 - ss_res / ss_tot;
}

absl::StatusOr<double> Rmse(const std::vector<double>& y, const std::vector<double>& s) {
  if (y.empty() || y.size() != s.size()) {
    return absl::InvalidArgumentError(
        "RMSE: experimental and simulated points must match and be non-empty");
  }
  double ss = 0;
  for (size_t k = 0; k < y.size(); ++k) ss += (y[k] - s[k]) * (y[k] - s[k]);
  return std::sqrt(ss / static_cast<double>(y.size()));
}

Term ExperimentTerm(const v1::Objective& objective, const v1::ExperimentCurve& experiment,
                    const v1::SimulatedCurve* simulated) {
  const double penalty =
      objective.failure_penalty() > 0 ? objective.failure_penalty() : kDefaultFailurePenalty;
  Term t{std::nan(""), penalty, true};
  if (simulated == nullptr) return t;
  const std::vector<double> y(experiment.mean().begin(), experiment.mean().end());
  const std::vector<double> s(simulated->mean().begin(), simulated->mean().end());
  absl::StatusOr<double> r2 = RSquared(y, s);
  if (objective.kind() == v1::OBJECTIVE_KIND_RMSE) {
    absl::StatusOr<double> e = Rmse(y, s);
    if (!e.ok() || !std::isfinite(*e)) return t;
    return Term{r2.ok() ? *r2 : std::nan(""), *e, false};
  }
  if (!r2.ok() || !std::isfinite(*r2)) return t;
  return Term{*r2, 1.0 - *r2, false};
}

double WeightedSum(const std::vector<Term>& terms, const std::vector<double>& weights) {
  double sum = 0;
  for (size_t e = 0; e < terms.size(); ++e) {
    const double w = e < weights.size() && weights[e] != 0 ? weights[e] : 1.0;
    sum += w * terms[e].value;
  }
  return sum;
}

}  // namespace bpmcal::server::campaign
