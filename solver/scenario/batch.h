// Many independent simulations as one batch (issue 11's batch mode): each member has its own
// set-up, observer and stop rules, and all members advance through one BatchBackend
// (solver/backend/backend.h), block by block. A member's result is the same bits as the same
// spec run alone by RunSimulation on the same backend (the driver and observer are the same
// code; only the batching differs).
#pragma once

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

// Runs every spec; the i-th entry is the i-th spec's result or error (a member that fails its
// validation, diverges or is cancelled fails alone; the others go on). A spec with
// scenario.speed_up runs on its own through RunSimulation (its probes are separate runs).
// `make_batch` null = CreateCpuBatch. The RunOptions callbacks are shared by all members and
// are called on the calling thread. An error of the factory fails every member.
std::vector<absl::StatusOr<v1::SimulationResult>> RunSimulationBatch(
    const std::vector<v1::SimulationSpec>& specs, const RunOptions& options = {},
    const BatchFactory& make_batch = nullptr);

}  // namespace bpmcal
