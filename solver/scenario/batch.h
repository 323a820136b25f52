// Many independent simulations as one batch (issue 11's batch mode): each member has its own
// set-up, observer and stop rules, and all members advance through one BatchBackend
// (solver/backend/backend.h), block by block. A member's result is the same bits as the same
// spec run alone by RunSimulation on the same backend (the driver and observer are the same
// code; only the batching differs).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/backend/backend.h"
#include "solver/scenario/run.h"

namespace bpmcal {

// Creates the batch backend for the members' resolved systems (pointers valid during the call).
using BatchFactory = std::function<absl::StatusOr<std::unique_ptr<BatchBackend>>(
    const std::vector<const SystemSpec*>& members)>;

// The CPU batch: one CpuBackend per member, advanced one after the other (the reference a
// device batch is compared with). options.threads as in RunOptions.
absl::StatusOr<std::unique_ptr<BatchBackend>> CreateCpuBatch(
    const std::vector<const SystemSpec*>& members, const BackendOptions& options);

// What one member of a batch is told and asked while it runs: RunOptions' callbacks, for that
// member alone (a worker's per-job heartbeat, cancel and VTK files). Any may be empty; all are
// called on RunSimulationBatch's calling thread, never concurrently.
struct MemberCallbacks {
  std::function<void(const RunProgress&)> on_progress;  // as RunOptions::on_progress
  std::function<bool()> cancelled;                      // true: this member stops, CANCELLED
  std::function<void(const Snapshot&)> on_snapshot;     // as RunOptions::on_snapshot
};

// Whether RunSimulationBatch advances `spec` inside the batch. Not: scenario.speed_up (its
// probes are separate runs, RunWithSpeedUp) and a bed compaction (bed_sha256 set: a large scene
// that takes a whole device, not one member's share). Such a spec runs alone through
// RunSimulation, with the same options and its own callbacks. Pure.
bool RunsInBatch(const v1::SimulationSpec& spec);

// Receives member k's outcome (its result, or its error) as soon as member k has ended. Called
// exactly once per member, on RunSimulationBatch's calling thread, between two block advances
// of the batch: the other members wait while it runs, so it should hand the outcome on rather
// than block (a worker queues it for its reporting thread, worker/worker.cc). Must not throw.
using MemberResultSink =
    std::function<void(std::size_t k, absl::StatusOr<v1::SimulationResult> outcome)>;

// Runs every spec and hands each member's outcome to `on_result` the moment that member ends,
// while the others go on (a member that fails its validation or set-up, diverges or is
// cancelled fails alone). The outcome is the same whenever it is handed over: a member that
// stopped is not advanced again, and its result is read from the state it stopped in, the
// same bits as the same spec run alone. Order: the members that fail validation or set-up and
// those for which RunsInBatch is false (run alone, one after the other) first, in spec order,
// then the batched ones as they end (those that end in the same block in spec order). Members
// may be of different kinds (compaction, free motion): each stops on its own rules.
// `make_batch` null = CreateCpuBatch; an error of the factory fails every batched member with it.
// Callbacks: `members` empty = options' callbacks, shared by all members; otherwise
// members.size() == specs.size() (else every member's outcome is INVALID_ARGUMENT) and member
// k's callbacks are members[k]'s alone (options' are not called); that includes the
// agglomerate packing of its set-up (progress with packing sweeps, cancel), as in
// RunSimulation. options.threads / exact_threads / backend apply to every member (backend: the
// members run alone). Runs on the calling thread; no exception escapes the solver's own code.
void RunSimulationBatch(const std::vector<v1::SimulationSpec>& specs, const RunOptions& options,
                        const BatchFactory& make_batch, const std::vector<MemberCallbacks>& members,
                        const MemberResultSink& on_result);

// The same, to the end of the whole batch: the i-th entry is the i-th spec's outcome.
std::vector<absl::StatusOr<v1::SimulationResult>> RunSimulationBatch(
    const std::vector<v1::SimulationSpec>& specs, const RunOptions& options = {},
    const BatchFactory& make_batch = nullptr, const std::vector<MemberCallbacks>& members = {});

}  // namespace bpmcal
