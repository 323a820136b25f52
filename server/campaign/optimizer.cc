#include "server/campaign/optimizer.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>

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

constexpr uint32_t kDefaultDesignRound = 8;

absl::StatusOr<std::string> RunDesign(const std::vector<std::vector<double>>& points,
                                      uint32_t concurrency, const BatchObjectiveFn& fn) {
  const size_t round = concurrency == 0 ? kDefaultDesignRound : concurrency;
  for (size_t i = 0; i < points.size(); i += round) {
    const std::vector<std::vector<double>> batch(
        points.begin() + i, points.begin() + std::min(points.size(), i + round));
    for (const std::optional<double>& v : fn(batch)) {
      if (!v) return std::string("stopped");
    }
  }
  return std::string("design_done");
}

// MULTI_START: Nelder–Mead runs on their own threads; this (the calling) thread gathers their
// requests into rounds and answers them (optimizer.h states the rules).
class MultiStart {
 public:
  MultiStart(const v1::Optimizer& o, const Box& box, const BatchObjectiveFn& fn)
      : o_(o),
        box_(box),
        fn_(fn),
        starts_(LatinHypercube(box.lower, box.upper, o.samples(), o.seed())) {}

  absl::StatusOr<std::string> Run() {
    const size_t width = o_.concurrency() != 0
                             ? o_.concurrency()
                             : std::min<size_t>(starts_.size(), kDefaultMultiStartConcurrency);
    slots_.resize(starts_.size());
    size_t next = 0;
    std::vector<size_t> active;  // start indices, ascending
    bool halt = false;
    absl::StatusOr<std::string> outcome = std::string("design_done");
    while (true) {
      while (!halt && active.size() < width && next < starts_.size()) {
        Launch(next);
        active.push_back(next++);
      }
      if (active.empty()) break;
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] {
        for (size_t i : active) {
          if (!slots_[i].asking && !slots_[i].finished) return false;
        }
        return true;
      });
      std::vector<size_t> asking;
      std::vector<size_t> still;
      for (size_t i : active) {
        Slot& s = slots_[i];
        if (s.finished) {
          lock.unlock();
          s.thread.join();
          lock.lock();
          if (!s.result.ok()) {
            if (outcome.ok()) outcome = s.result.status();  // the first failing start
            halt = true;
          } else if (*s.result == "stopped") {
            if (outcome.ok()) outcome = std::string("stopped");
            halt = true;
          }
          continue;
        }
        still.push_back(i);
        asking.push_back(i);
      }
      active = still;
      if (asking.empty()) continue;
      std::vector<std::optional<double>> answers(asking.size());
      if (!halt) {
        std::vector<std::vector<double>> points;
        for (size_t i : asking) points.push_back(slots_[i].point);
        lock.unlock();
        answers = fn_(points);
        lock.lock();
        answers.resize(asking.size());
      }
      for (size_t k = 0; k < asking.size(); ++k) {
        slots_[asking[k]].answer = answers[k];
        slots_[asking[k]].asking = false;
        slots_[asking[k]].answered = true;
        // A nullopt stops that run; the others are halted at their next request.
        if (!answers[k]) halt = true;
      }
      lock.unlock();
      cv_.notify_all();
    }
    return outcome;
  }

 private:
  struct Slot {
    std::thread thread;
    bool asking = false;    // `point` waits for an answer
    bool answered = false;  // `answer` is for the last request
    bool finished = false;
    std::vector<double> point;
    std::optional<double> answer;
    absl::StatusOr<std::string> result = std::string("");
  };

  void Launch(size_t i) {
    slots_[i].thread = std::thread([this, i] {
      const ObjectiveFn ask = [this, i](const std::vector<double>& u) -> std::optional<double> {
        std::unique_lock<std::mutex> lock(mu_);
        Slot& s = slots_[i];
        s.point = u;
        s.asking = true;
        s.answered = false;
        cv_.notify_all();
        cv_.wait(lock, [&] { return s.answered; });
        return s.answer;
      };
      absl::StatusOr<std::string> r =
          RunLocal(v1::ALGORITHM_NELDER_MEAD, o_, box_, starts_[i], ask);
      std::lock_guard<std::mutex> lock(mu_);
      slots_[i].result = std::move(r);
      slots_[i].finished = true;
      cv_.notify_all();
    });
  }

  const v1::Optimizer& o_;
  const Box& box_;
  const BatchObjectiveFn& fn_;
  const std::vector<std::vector<double>> starts_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Slot> slots_;  // sized once before any thread starts
};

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
                                         const BatchObjectiveFn& fn) {
  switch (o.algorithm()) {
    case v1::ALGORITHM_GRID:
      return RunDesign(GridDesign(box.lower, box.upper, o.grid_points()), o.concurrency(), fn);
    case v1::ALGORITHM_LHS:
      return RunDesign(LatinHypercube(box.lower, box.upper, o.samples(), o.seed()), o.concurrency(),
                       fn);
    case v1::ALGORITHM_MULTI_START:
      return MultiStart(o, box, fn).Run();
    default: {
      const ObjectiveFn one = [&fn](const std::vector<double>& u) { return fn({u})[0]; };
      return RunLocal(o.algorithm(), o, box, box.start, one);
    }
  }
}

absl::StatusOr<std::string> RunOptimizer(const v1::Optimizer& o, const Box& box,
                                         const ObjectiveFn& fn) {
  return RunOptimizer(o, box, [&fn](const std::vector<std::vector<double>>& points) {
    std::vector<std::optional<double>> out(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      out[i] = fn(points[i]);
      if (!out[i]) break;
    }
    return out;
  });
}

}  // namespace bpmcal::server::campaign
