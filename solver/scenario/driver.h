// One run driven step block by step block: the part of RunSimulation between the set-up and
// the result, written as a resumable object so that one loop can drive a lone Backend
// (RunSimulation) or every member of a BatchBackend (RunSimulationBatch, batch.h) with the
// same code. Not thread-safe; RunOptions callbacks run on the calling thread.
#pragma once

#include <chrono>
#include <memory>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/backend/backend.h"
#include "solver/scenario/observer.h"
#include "solver/scenario/protocol.h"
#include "solver/scenario/run.h"

namespace bpmcal::internal {

// The set-up's agglomerate-packing control (SetUpRun) from a run's callbacks: `cancelled` polled,
// progress reported with the packing sweeps (fraction 0). `options` must outlive the result.
ExpandControl PackingControl(const RunOptions& options);

class RunDriver {
 public:
  // `spec` and `options` must outlive the driver. `run` is the spec's SetUpRun; wall_start
  // is when the caller began (the set-up counts in facts.wall_time_s).
  RunDriver(const v1::SimulationSpec& spec, RunSetup run, const RunOptions& options,
            std::chrono::steady_clock::time_point wall_start);
  RunDriver(const RunDriver&) = delete;  // the observer refers to members
  RunDriver& operator=(const RunDriver&) = delete;
  const RunSetup& setup() const { return run_; }

  // Observes the state at t = 0 (the backend was just created from setup().system).
  void Start(const SceneReader& sys);
  bool done() const { return done_; }
  // The next block to run; only while !done().
  AdvanceRequest Request(const SceneReader& sys) const { return observer_->Next(sys); }
  // After the backend ran the block: divergence, observation, progress, cancellation.
  void OnAdvanced(const SceneReader& sys, const AdvanceResult& adv);
  // The result once done(): the outputs and facts, or the error (ABORTED divergence, CANCELLED).
  absl::StatusOr<v1::SimulationResult> Finish(const SceneReader& sys);

 private:
  const v1::SimulationSpec& spec_;
  RunSetup run_;
  const RunOptions& options_;
  v1::SimulationResult result_;
  std::optional<RunObserver> observer_;
  std::chrono::steady_clock::time_point wall_start_, loop_start_;
  v1::StopReason reason_ = v1::STOP_REASON_UNSPECIFIED;
  absl::Status error_;
  bool done_ = false;
};

}  // namespace bpmcal::internal
