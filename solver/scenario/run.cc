// RunSimulation: the loop. Protocol set-up and defaults (protocol.h), the stop-rule observer
// (observer.h) and a Backend (solver/backend/backend.h; the CPU backend today) are its parts;
// the outputs are those of physics.md §3.
#include "solver/scenario/run.h"

#include <chrono>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/base/version.h"
#include "common/formats/validate.h"
#include "solver/backend/backend.h"
#include "solver/scenario/observer.h"
#include "solver/scenario/protocol.h"
#include "solver/scenario/quasistatic.h"
#include "solver/scenario/threads.h"
#include "solver/structure/agglomerate.h"

namespace bpmcal {

absl::StatusOr<v1::Scene> PrepareScene(const v1::Scene& scene, v1::StructureStats* stats) {
  return ExpandAgglomerate(scene, stats);
}

absl::StatusOr<v1::SimulationResult> RunSimulation(const v1::SimulationSpec& spec,
                                                   const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (auto st = ValidateSpec(spec); !st.ok()) return st;
  const v1::Scenario& sc = spec.scenario();
  if (sc.has_speed_up()) return internal::RunWithSpeedUp(spec, options);  // quasistatic.cc
  absl::StatusOr<RunSetup> set_up = SetUpRun(spec);
  if (!set_up.ok()) return set_up.status();
  const RunSetup& run = *set_up;

  // threads.h: the one rule (size, usable cores, the caller's bound); results never depend on it.
  BackendOptions bo;
  bo.threads =
      options.exact_threads && options.threads > 0
          ? options.threads
          : ThreadsForRun(options.threads, run.system.particle_count() + run.system.bond_count());
  absl::StatusOr<std::unique_ptr<Backend>> created =
      options.backend ? options.backend(run.system, bo) : CreateCpuBackend(run.system, bo);
  if (!created.ok()) return created.status();
  Backend& sys = **created;

  v1::SimulationResult result;
  *result.mutable_structure() = run.structure;
  internal::RunObserver observer(spec, run, options, &result);
  const std::uint64_t progress_every = run.progress_every_steps;
  const auto loop_start = std::chrono::steady_clock::now();
  v1::StopReason reason = observer.Observe(sys);
  while (reason == v1::STOP_REASON_UNSPECIFIED) {
    const AdvanceResult adv = sys.Advance(observer.Next(sys));
    if (adv.diverged_particle >= 0) {
      return absl::AbortedError(absl::StrFormat("diverged at step %d, t = %.9g s: %s", sys.steps(),
                                                sys.time(), adv.cause));
    }
    reason = observer.Observe(sys);
    if (sys.steps() % progress_every == 0) {
      if (options.on_progress) {
        RunProgress p = observer.Progress(sys);
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
        p.steps_per_s = secs > 0.0 ? sys.steps() / secs : 0.0;
        options.on_progress(p);
      }
      if (options.cancelled && options.cancelled()) {
        return absl::CancelledError(
            absl::StrFormat("cancelled at step %d, t = %.9g s", sys.steps(), sys.time()));
      }
    }
  }
  observer.Finish(sys);

  const double loop_secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  v1::RunFacts* f = result.mutable_facts();
  if (sc.has_compaction()) {
    f->mutable_speed_up()->set_factor(1.0);  // RunWithSpeedUp overwrites this
    f->mutable_speed_up()->set_experimental_velocity_m_s(run.piston_velocity_m_s);
    f->mutable_speed_up()->set_piston_velocity_m_s(run.piston_velocity_m_s);
  }
  const double first_contact = observer.first_contact_s();
  f->set_steps(sys.steps());
  f->set_time_step_s(run.system.time_step_s);
  f->set_model_time_s(sys.time());
  f->set_wall_time_s(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  f->set_steps_per_s(loop_secs > 0.0 ? sys.steps() / loop_secs : 0.0);
  f->set_backend(sys.backend_name());
  f->set_device(sys.device());
  f->set_seed(spec.scene().has_agglomerate() ? spec.scene().agglomerate().seed() : 0);
  f->set_code_version(CodeVersion());
  f->set_stop_reason(reason);
  f->set_first_contact_time_s(first_contact >= 0.0 ? first_contact : 0.0);
  f->set_recommended_time_step_s(run.recommended_time_step_s);
  f->set_neighbor_rebuilds(sys.rebuilds());
  f->set_threads(sys.threads());
  const OverlapReport ov = sys.overlap_report();
  v1::OverlapWarning* w = f->mutable_overlaps();
  w->set_threshold_ratio(ov.threshold_ratio);
  w->set_contacts(ov.contacts);
  w->set_max_ratio(ov.max_ratio);
  if (ov.contacts > 0) w->set_first_time_s(ov.first_time_s);
  return result;
}

}  // namespace bpmcal
