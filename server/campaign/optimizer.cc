#include "server/campaign/optimizer.h"

#include <nlopt.h>

#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "server/campaign/parameter_space.h"

namespace bpmcal::server::campaign {
namespace {

constexpr double kDefaultTol = 1e-4;  // fminsearch's TolX and TolFun defaults

struct Callback {
  const ObjectiveFn* fn;
  nlopt_opt opt;
  bool stopped = false;
};

double NloptObjective(unsigned n, const double* x, double* /*grad*/, void* data) {
  auto* cb = static_cast<Callback*>(data);
  std::optional<double> v = (*cb->fn)(std::vector<double>(x, x + n));
  if (!v) {
    cb->stopped = true;
    nlopt_force_stop(cb->opt);
    return HUGE_VAL;
  }
  return *v;
}

nlopt_algorithm ToNlopt(v1::Algorithm a) {
  switch (a) {
    case v1::ALGORITHM_SBPLX:
      return NLOPT_LN_SBPLX;
    case v1::ALGORITHM_BOBYQA:
      return NLOPT_LN_BOBYQA;
    case v1::ALGORITHM_COBYLA:
      return NLOPT_LN_COBYLA;
    default:
      return NLOPT_LN_NELDERMEAD;
  }
}

// One local NLopt run from `start`. Returns the stop reason.
absl::StatusOr<std::string> RunLocal(v1::Algorithm algorithm, const v1::Optimizer& o,
                                     const Box& box, std::vector<double> x, const ObjectiveFn& fn) {
  const unsigned n = static_cast<unsigned>(x.size());
  nlopt_opt opt = nlopt_create(ToNlopt(algorithm), n);
  if (opt == nullptr) return absl::InternalError("nlopt_create failed");
  Callback cb{&fn, opt};
  nlopt_set_lower_bounds(opt, box.lower.data());
  nlopt_set_upper_bounds(opt, box.upper.data());
  nlopt_set_min_objective(opt, NloptObjective, &cb);
  const std::vector<double> dx = FminsearchInitialStep(x);
  nlopt_set_initial_step(opt, dx.data());
  const double tx = o.tol_x() == 0 ? kDefaultTol : o.tol_x();
  const double tf = o.tol_fun() == 0 ? kDefaultTol : o.tol_fun();
  if (tx > 0) nlopt_set_xtol_rel(opt, tx);
  if (tf > 0) nlopt_set_ftol_abs(opt, tf);
  double minf = 0;
  const nlopt_result r = nlopt_optimize(opt, x.data(), &minf);
  nlopt_destroy(opt);
  if (cb.stopped || r == NLOPT_FORCED_STOP) return std::string("stopped");
  switch (r) {
    case NLOPT_XTOL_REACHED:
      return std::string("xtol");
    case NLOPT_FTOL_REACHED:
      return std::string("ftol");
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
      return std::string("converged");
    case NLOPT_ROUNDOFF_LIMITED:
      return std::string("roundoff_limited");
    default:
      return absl::InternalError(absl::StrCat("NLopt failed with code ", static_cast<int>(r)));
  }
}

absl::StatusOr<std::string> RunDesign(const std::vector<std::vector<double>>& points,
                                      const ObjectiveFn& fn) {
  for (const auto& p : points) {
    if (!fn(p)) return std::string("stopped");
  }
  return std::string("design_done");
}

}  // namespace

std::vector<std::vector<double>> GridDesign(const std::vector<double>& lower,
                                            const std::vector<double>& upper, uint32_t points) {
  const size_t d = lower.size();
  std::vector<std::vector<double>> out;
  std::vector<uint32_t> idx(d, 0);
  while (true) {
    std::vector<double> p(d);
    for (size_t i = 0; i < d; ++i) {
      // Both ends exactly on the bounds.
      p[i] = idx[i] + 1 == points ? upper[i]
                                  : lower[i] + (upper[i] - lower[i]) * idx[i] / (points - 1.0);
    }
    out.push_back(std::move(p));
    size_t k = d;
    while (k > 0) {
      --k;
      if (++idx[k] < points) break;
      idx[k] = 0;
      if (k == 0) return out;
    }
    if (d == 0) return out;
  }
}

std::vector<std::vector<double>> LatinHypercube(const std::vector<double>& lower,
                                                const std::vector<double>& upper, uint32_t n,
                                                uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1p-53; };  // [0, 1)
  const size_t d = lower.size();
  std::vector<std::vector<double>> out(n, std::vector<double>(d));
  for (size_t i = 0; i < d; ++i) {
    std::vector<uint32_t> strata(n);
    for (uint32_t k = 0; k < n; ++k) strata[k] = k;
    for (uint32_t k = n; k > 1; --k) {  // Fisher–Yates with the raw generator (portable)
      std::swap(strata[k - 1], strata[rng() % k]);
    }
    for (uint32_t k = 0; k < n; ++k) {
      out[k][i] = lower[i] + (upper[i] - lower[i]) * (strata[k] + uniform()) / n;
    }
  }
  return out;
}

absl::StatusOr<std::string> RunOptimizer(const v1::Optimizer& o, const Box& box,
                                         const ObjectiveFn& fn) {
  switch (o.algorithm()) {
    case v1::ALGORITHM_GRID:
      return RunDesign(GridDesign(box.lower, box.upper, o.grid_points()), fn);
    case v1::ALGORITHM_LHS:
      return RunDesign(LatinHypercube(box.lower, box.upper, o.samples(), o.seed()), fn);
    case v1::ALGORITHM_MULTI_START: {
      for (const auto& start : LatinHypercube(box.lower, box.upper, o.samples(), o.seed())) {
        absl::StatusOr<std::string> r = RunLocal(v1::ALGORITHM_NELDER_MEAD, o, box, start, fn);
        if (!r.ok() || *r == "stopped") return r;
      }
      return std::string("design_done");
    }
    default:
      return RunLocal(o.algorithm(), o, box, box.start, fn);
  }
}

}  // namespace bpmcal::server::campaign
