#include "solver/scenario/batch.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "solver/scenario/driver.h"
#include "solver/scenario/protocol.h"
#include "solver/scenario/threads.h"

namespace bpmcal {
namespace {

class CpuBatch final : public BatchBackend {
 public:
  explicit CpuBatch(std::vector<std::unique_ptr<Backend>> members) : members_(std::move(members)) {}
  std::size_t size() const override { return members_.size(); }
  SceneReader& member(std::size_t k) override { return *members_[k]; }
  void Advance(absl::Span<const AdvanceRequest> requests,
               absl::Span<AdvanceResult> results) override {
    for (std::size_t k = 0; k < members_.size(); ++k) {
      results[k] = requests[k].max_steps > 0 ? members_[k]->Advance(requests[k]) : AdvanceResult{};
    }
  }

 private:
  std::vector<std::unique_ptr<Backend>> members_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<BatchBackend>> CreateCpuBatch(
    const std::vector<const SystemSpec*>& members, const BackendOptions& options) {
  std::vector<std::unique_ptr<Backend>> backends;
  for (const SystemSpec* s : members) {
    absl::StatusOr<std::unique_ptr<Backend>> b = CreateCpuBackend(*s, options);
    if (!b.ok()) return b.status();
    backends.push_back(*std::move(b));
  }
  return std::unique_ptr<BatchBackend>(new CpuBatch(std::move(backends)));
}

bool RunsInBatch(const v1::SimulationSpec& spec) {
  return !spec.scenario().has_speed_up() && spec.bed_sha256().empty();
}

void RunSimulationBatch(const std::vector<v1::SimulationSpec>& specs, const RunOptions& options,
                        const BatchFactory& make_batch, const std::vector<MemberCallbacks>& members,
                        const MemberResultSink& on_result) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!members.empty() && members.size() != specs.size()) {
    for (std::size_t k = 0; k < specs.size(); ++k) {
      on_result(k, absl::InvalidArgumentError(absl::StrCat("RunSimulationBatch: ", members.size(),
                                                           " member callbacks for ", specs.size(),
                                                           " specs")));
    }
    return;
  }
  // Each member's own options: the shared ones with its callbacks (the drivers keep references).
  std::vector<RunOptions> own(specs.size(), options);
  for (std::size_t k = 0; k < members.size(); ++k) {
    own[k].on_progress = members[k].on_progress;
    own[k].cancelled = members[k].cancelled;
    own[k].on_snapshot = members[k].on_snapshot;
  }
  // Set-ups; members that fail here or do not batch are settled on their own.
  std::vector<std::unique_ptr<internal::RunDriver>> drivers;
  std::vector<std::size_t> index;  // driver -> spec
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (auto st = ValidateSpec(specs[k]); !st.ok()) {
      on_result(k, st);
      continue;
    }
    if (!RunsInBatch(specs[k])) {
      on_result(k, RunSimulation(specs[k], own[k]));
      continue;
    }
    absl::StatusOr<RunSetup> run = SetUpRun(specs[k], internal::PackingControl(own[k]));
    if (!run.ok()) {
      on_result(k, run.status());
      continue;
    }
    drivers.push_back(
        std::make_unique<internal::RunDriver>(specs[k], *std::move(run), own[k], wall_start));
    index.push_back(k);
  }
  if (drivers.empty()) return;
  std::vector<const SystemSpec*> systems;
  for (const auto& d : drivers) systems.push_back(&d->setup().system);
  std::size_t largest = 0;
  for (const SystemSpec* s : systems) {
    largest = std::max(largest, s->particle_count() + s->bond_count());
  }
  BackendOptions bo;  // threads.h's rule for the largest member; results never depend on it
  bo.threads = options.exact_threads && options.threads > 0
                   ? options.threads
                   : ThreadsForRun(options.threads, largest);
  absl::StatusOr<std::unique_ptr<BatchBackend>> batch =
      make_batch ? make_batch(systems) : CreateCpuBatch(systems, bo);
  if (!batch.ok()) {
    for (std::size_t k : index) on_result(k, batch.status());
    return;
  }
  BatchBackend& b = **batch;
  // A member that has stopped gets no more steps (an empty request), so its state stays the
  // one it stopped in and Finish reads the same bits now as at the end of the batch.
  std::vector<bool> finished(drivers.size(), false);
  const auto finish = [&](std::size_t m) {
    finished[m] = true;
    on_result(index[m], drivers[m]->Finish(b.member(m)));
  };
  for (std::size_t m = 0; m < drivers.size(); ++m) {
    drivers[m]->Start(b.member(m));
    if (drivers[m]->done()) finish(m);  // stopped at t = 0
  }
  std::vector<AdvanceRequest> requests(drivers.size());
  std::vector<AdvanceResult> results(drivers.size());
  for (;;) {
    bool any = false;
    for (std::size_t m = 0; m < drivers.size(); ++m) {
      requests[m] = finished[m] ? AdvanceRequest{} : drivers[m]->Request(b.member(m));
      any = any || !finished[m];
    }
    if (!any) break;
    b.Advance(requests, absl::MakeSpan(results));
    for (std::size_t m = 0; m < drivers.size(); ++m) {
      if (requests[m].max_steps == 0) continue;
      drivers[m]->OnAdvanced(b.member(m), results[m]);
      if (drivers[m]->done()) finish(m);
    }
  }
}

std::vector<absl::StatusOr<v1::SimulationResult>> RunSimulationBatch(
    const std::vector<v1::SimulationSpec>& specs, const RunOptions& options,
    const BatchFactory& make_batch, const std::vector<MemberCallbacks>& members) {
  std::vector<absl::StatusOr<v1::SimulationResult>> out(specs.size(),
                                                        absl::UnknownError("not run"));
  RunSimulationBatch(specs, options, make_batch, members,
                     [&out](std::size_t k, absl::StatusOr<v1::SimulationResult> outcome) {
                       out[k] = std::move(outcome);
                     });
  return out;
}

}  // namespace bpmcal
