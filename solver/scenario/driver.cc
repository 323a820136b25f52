#include "solver/scenario/driver.h"

#include <utility>

#include "absl/strings/str_format.h"
#include "common/base/version.h"

namespace bpmcal::internal {

ExpandControl PackingControl(const RunOptions& options) {
  ExpandControl expand;
  expand.cancelled = options.cancelled;
  if (options.on_progress) {
    expand.on_sweep = [&options](std::uint32_t sweeps, std::uint32_t max_sweeps, double) {
      RunProgress p;
      p.packing_sweeps = sweeps;
      p.packing_max_sweeps = max_sweeps;
      options.on_progress(p);
    };
  }
  return expand;
}

RunDriver::RunDriver(const v1::SimulationSpec& spec, RunSetup run, const RunOptions& options,
                     std::chrono::steady_clock::time_point wall_start)
    : spec_(spec), run_(std::move(run)), options_(options), wall_start_(wall_start) {
  *result_.mutable_structure() = run_.structure;
  observer_.emplace(spec_, run_, options_, &result_);
}

void RunDriver::Start(const SceneReader& sys) {
  loop_start_ = std::chrono::steady_clock::now();
  reason_ = observer_->Observe(sys);
  done_ = reason_ != v1::STOP_REASON_UNSPECIFIED;
}

void RunDriver::OnAdvanced(const SceneReader& sys, const AdvanceResult& adv) {
  if (adv.diverged_particle >= 0) {
    error_ = absl::AbortedError(
        absl::StrFormat("diverged at step %d, t = %.9g s: %s", sys.steps(), sys.time(), adv.cause));
    done_ = true;
    return;
  }
  reason_ = observer_->Observe(sys);
  done_ = reason_ != v1::STOP_REASON_UNSPECIFIED;
  if (sys.steps() % run_.progress_every_steps == 0) {
    if (options_.on_progress) {
      RunProgress p = observer_->Progress(sys);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start_).count();
      p.steps_per_s = secs > 0.0 ? sys.steps() / secs : 0.0;
      options_.on_progress(p);
    }
    if (options_.cancelled && options_.cancelled()) {
      error_ = absl::CancelledError(
          absl::StrFormat("cancelled at step %d, t = %.9g s", sys.steps(), sys.time()));
      done_ = true;
    }
  }
}

absl::StatusOr<v1::SimulationResult> RunDriver::Finish(const SceneReader& sys) {
  if (!error_.ok()) return error_;
  observer_->Finish(sys);
  const double loop_secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start_).count();
  v1::RunFacts* f = result_.mutable_facts();
  if (spec_.scenario().has_compaction()) {
    f->mutable_speed_up()->set_factor(1.0);  // RunWithSpeedUp overwrites this
    f->mutable_speed_up()->set_experimental_velocity_m_s(run_.piston_velocity_m_s);
    f->mutable_speed_up()->set_piston_velocity_m_s(run_.piston_velocity_m_s);
  }
  const double first_contact = observer_->first_contact_s();
  f->set_steps(sys.steps());
  f->set_time_step_s(run_.system.time_step_s);
  f->set_model_time_s(sys.time());
  f->set_wall_time_s(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count());
  f->set_steps_per_s(loop_secs > 0.0 ? sys.steps() / loop_secs : 0.0);
  f->set_backend(sys.backend_name());
  f->set_device(sys.device());
  f->set_seed(spec_.scene().has_agglomerate() ? spec_.scene().agglomerate().seed() : 0);
  f->set_code_version(CodeVersion());
  f->set_stop_reason(reason_);
  f->set_first_contact_time_s(first_contact >= 0.0 ? first_contact : 0.0);
  f->set_recommended_time_step_s(run_.recommended_time_step_s);
  f->set_neighbor_rebuilds(sys.rebuilds());
  f->set_threads(sys.threads());
  const OverlapReport ov = sys.overlap_report();
  v1::OverlapWarning* w = f->mutable_overlaps();
  w->set_threshold_ratio(ov.threshold_ratio);
  w->set_contacts(ov.contacts);
  w->set_max_ratio(ov.max_ratio);
  if (ov.contacts > 0) w->set_first_time_s(ov.first_time_s);
  return std::move(result_);
}

}  // namespace bpmcal::internal
