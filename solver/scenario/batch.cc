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

std::vector<absl::StatusOr<v1::SimulationResult>> RunSimulationBatch(
    const std::vector<v1::SimulationSpec>& specs, const RunOptions& options,
    const BatchFactory& make_batch, const std::vector<MemberCallbacks>& members) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!members.empty() && members.size() != specs.size()) {
    return std::vector<absl::StatusOr<v1::SimulationResult>>(
        specs.size(),
        absl::InvalidArgumentError(absl::StrCat("RunSimulationBatch: ", members.size(),
                                                " member callbacks for ", specs.size(), " specs")));
  }
  std::vector<absl::StatusOr<v1::SimulationResult>> out(specs.size(),
                                                        absl::UnknownError("not run"));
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
      out[k] = st;
      continue;
    }
    if (!RunsInBatch(specs[k])) {
      out[k] = RunSimulation(specs[k], own[k]);
      continue;
    }
    absl::StatusOr<RunSetup> run = SetUpRun(specs[k], internal::PackingControl(own[k]));
    if (!run.ok()) {
      out[k] = run.status();
      continue;
    }
    drivers.push_back(
        std::make_unique<internal::RunDriver>(specs[k], *std::move(run), own[k], wall_start));
    index.push_back(k);
  }
  if (drivers.empty()) return out;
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
    for (std::size_t k : index) out[k] = batch.status();
    return out;
  }
  BatchBackend& b = **batch;
  for (std::size_t m = 0; m < drivers.size(); ++m) drivers[m]->Start(b.member(m));
  std::vector<AdvanceRequest> requests(drivers.size());
  std::vector<AdvanceResult> results(drivers.size());
  for (;;) {
    bool any = false;
    for (std::size_t m = 0; m < drivers.size(); ++m) {
      requests[m] = drivers[m]->done() ? AdvanceRequest{} : drivers[m]->Request(b.member(m));
      any = any || !drivers[m]->done();
    }
    if (!any) break;
    b.Advance(requests, absl::MakeSpan(results));
    for (std::size_t m = 0; m < drivers.size(); ++m) {
      if (requests[m].max_steps > 0) drivers[m]->OnAdvanced(b.member(m), results[m]);
    }
  }
  for (std::size_t m = 0; m < drivers.size(); ++m) out[index[m]] = drivers[m]->Finish(b.member(m));
  return out;
}

}  // namespace bpmcal
