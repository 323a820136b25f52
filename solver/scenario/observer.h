// The stop-rule observer of one run: records the outputs that are due (curve, bond statistics,
// snapshots, state samples, the quasi-static report), decides the stop, and tells the loop how
// far the backend may run before the next thing is due (backend.h's K-step contract).
//
// Equivalence with observing every step: every rule is either a wall-force threshold, which
// the backend checks every step (a WallForceWatch: trigger force, stop force), or a predicate
// on t = n Δt that is monotone in n (model-time intervals, output times, the piston
// displacement v_p (t − t_c) once the first contact t_c is known). Next() finds the first step
// at which such a predicate holds with the very expressions Observe() evaluates, so Observe()
// runs exactly at the steps where observing every step would have done something; at any
// other step it would do nothing. One run's results are therefore the same bits whatever K
// the backend runs per call.
//
// Resumable (no loop inside): one driver loop can run many observers against the members of a
// BatchBackend. Not thread-safe; callbacks of RunOptions run on the calling thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/backend/backend.h"
#include "solver/scenario/bed_outputs.h"
#include "solver/scenario/outputs.h"
#include "solver/scenario/protocol.h"
#include "solver/scenario/quasistatic.h"
#include "solver/scenario/run.h"

namespace bpmcal::internal {

class RunObserver {
 public:
  // `spec`, `run`, `options` and `result` must outlive the observer; `result` gets the samples.
  RunObserver(const v1::SimulationSpec& spec, const RunSetup& run, const RunOptions& options,
              v1::SimulationResult* result);

  // Records what is due at the current state of `sys`; returns the stop reason reached, or
  // STOP_REASON_UNSPECIFIED to go on.
  v1::StopReason Observe(const SceneReader& sys);
  // How far to advance from the current state: up to the first step at which Observe() has
  // something to do, at most to the next progress step (a multiple of progress_every_steps);
  // with the wall-force watches in force. max_steps >= 1.
  AdvanceRequest Next(const SceneReader& sys) const;
  // Final samples at the stop (curve point, snapshot, bond statistics) and the quasi-static
  // report; the run facts stay the caller's.
  void Finish(const SceneReader& sys);

  // Progress at the current state: fraction of the nearest stop rule, piston force,
  // displacement (steps, time and speed are the caller's).
  RunProgress Progress(const SceneReader& sys) const;
  double first_contact_s() const { return first_contact_; }  // −1 before the first contact
  double displacement(const SceneReader& sys) const;

 private:
  double DisplacementAt(double t) const;
  double PistonForce(const SceneReader& sys) const;
  void Offer(const SceneReader& sys, bool force);
  void TakeSnapshot(const SceneReader& sys, bool final);

  const v1::Scenario& sc_;
  const RunSetup& run_;
  const RunOptions& options_;
  v1::SimulationResult* result_;
  CurveRecorder curve_;
  std::optional<QuasiStaticMonitor> quasi_;
  std::optional<BeadTracker> beads_;  // created at the first Observe (the state at t = 0)
  std::uint64_t settle_every_ = 100;  // steps between settling checks (DynamicRun.settle)
  int quasi_seen_ = 0;                // curve points already sampled by quasi_
  double end_time_ = 0.0;
  double t_slack_ = 0.0;
  double first_contact_ = -1.0;
  double next_bond_ = 0.0, next_vtk_ = 0.0;
  int next_state_ = 0;
  std::uint64_t last_snapshot_step_ = ~std::uint64_t{0};
  std::vector<BondRecord> bonds_;  // snapshot scratch
  std::vector<std::uint32_t> snap_ij_;
  std::vector<std::uint8_t> snap_state_;
  std::vector<double> snap_stress_;
  std::vector<Vec3> snap_v_;
};

}  // namespace bpmcal::internal
