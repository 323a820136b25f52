#include "server/campaign/engine.h"

#include <openssl/sha.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/formats/bed_file.h"
#include "common/formats/validate.h"
#include "server/campaign/bed_configs.h"
#include "server/campaign/objective.h"
#include "server/campaign/optimizer.h"
#include "server/campaign/parameter_space.h"
#include "server/campaign/spec_check.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server::campaign {

std::string PointHash(const std::vector<double>& u) {
  std::string bytes;
  bytes.reserve(u.size() * 8);
  for (double v : u) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int b = 0; b < 8; ++b) bytes.push_back(static_cast<char>((bits >> (8 * b)) & 0xff));
  }
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), digest);
  std::string hex;
  for (unsigned char c : digest) absl::StrAppendFormat(&hex, "%02x", c);
  return hex;
}

struct CampaignEngine::Run {
  CampaignRecord rec;
  std::optional<ParameterSpace> space;
  std::vector<std::string> names;
  uint32_t max_trials = 0;
  // Optimizer thread only.
  std::map<std::string, TrialRecord> finished;  // by hash
  std::map<std::string, TrialRecord> running;   // by hash: running when the coordinator died
  uint32_t last_seq = 0;
  uint32_t started = 0;  // trials created (finished or running): the budget counts these
  double running_s = 0;
  std::string stop_reason;
  absl::Status error;
  // Bed experiments: the bed file hash of each configuration, by experiment index (empty for
  // other experiments). Filled by PrepareBeds before the optimizer starts.
  std::vector<std::vector<std::string>> beds;
  // Guarded by the engine's mu_.
  bool paused = false;
  bool cancelled = false;
  std::thread thread;
};

namespace {

bool Terminal(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

}  // namespace

CampaignEngine::CampaignEngine(JobQueue* queue, SqliteStore* store, const Clock* clock,
                               EngineOptions options)
    : queue_(queue),
      store_(store),
      campaigns_(store),
      beds_(store),
      clock_(clock),
      options_(options) {}

CampaignEngine::~CampaignEngine() { Shutdown(); }

void CampaignEngine::Shutdown() {
  std::map<std::string, std::unique_ptr<Run>> runs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutdown_ = true;
  }
  cv_.notify_all();
  // Threads may still read runs_ entries (their own) and take mu_; join outside the lock.
  std::vector<std::thread*> threads;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [id, run] : runs_) threads.push_back(&run->thread);
  }
  for (std::thread* t : threads) {
    if (t->joinable()) t->join();
  }
}

bool CampaignEngine::IsShutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  return shutdown_;
}

void CampaignEngine::Bump(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++versions_[id];
  }
  cv_.notify_all();
}

uint64_t CampaignEngine::WaitChange(const std::string& id, uint64_t seen,
                                    std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  uint64_t& v = versions_[id];
  if (v == 0) v = 1;
  cv_.wait_for(lock, timeout, [&] { return shutdown_ || versions_[id] > seen; });
  return versions_[id];
}

absl::Status CampaignEngine::ResumeAll() {
  absl::StatusOr<std::vector<std::string>> ids = campaigns_.UnfinishedCampaignIds();
  if (!ids.ok()) return ids.status();
  std::lock_guard<std::mutex> lock(mu_);
  if (resumed_ || shutdown_) return absl::OkStatus();
  resumed_ = true;
  for (const std::string& id : *ids) {
    absl::StatusOr<std::optional<CampaignRecord>> rec = campaigns_.GetCampaign(id);
    if (!rec.ok()) return rec.status();
    if (!rec->has_value()) continue;
    spdlog::info("campaign {}: resuming by replay ({})", id,
                 (*rec)->state == v1::CAMPAIGN_STATE_PAUSED ? "paused" : "running");
    StartLocked(std::move(**rec));
  }
  return absl::OkStatus();
}

void CampaignEngine::StartLocked(CampaignRecord record) {
  auto run = std::make_unique<Run>();
  run->paused = record.state == v1::CAMPAIGN_STATE_PAUSED;
  run->rec = std::move(record);
  Run* p = run.get();
  const std::string id = p->rec.id;
  runs_[id] = std::move(run);
  if (versions_[id] == 0) versions_[id] = 1;
  p->thread = std::thread([this, p] { RunLoop(p); });
}

absl::StatusOr<std::string> CampaignEngine::Create(const v1::CampaignSpec& spec,
                                                   const v1::JobRequirements& requirements) {
  absl::StatusOr<ParameterSpace> space = ParameterSpace::Create(spec);
  if (!space.ok()) return space.status();
  std::lock_guard<std::mutex> lock(mu_);
  if (shutdown_) return absl::UnavailableError("shutting down");
  if (next_number_ == 0) {
    absl::StatusOr<int64_t> max = campaigns_.MaxCampaignNumber();
    if (!max.ok()) return max.status();
    next_number_ = *max + 1;
  }
  CampaignRecord rec;
  rec.id = absl::StrCat("campaign-", next_number_);
  rec.name = spec.name();
  rec.state = v1::CAMPAIGN_STATE_RUNNING;
  rec.spec = spec;
  rec.requirements = requirements;
  rec.created_ms = rec.updated_ms = clock_->NowMs();
  if (absl::Status s = campaigns_.CreateCampaign(rec, space->names()); !s.ok()) return s;
  ++next_number_;
  spdlog::info("campaign {} created: {} parameters, {} experiments", rec.id, spec.parameters_size(),
               spec.experiments_size());
  const std::string id = rec.id;
  StartLocked(std::move(rec));
  return id;
}

void CampaignEngine::RunLoop(Run* run) {
  const std::string id = run->rec.id;
  absl::StatusOr<std::string> reason = absl::InternalError("not started");
  absl::StatusOr<ParameterSpace> space = ParameterSpace::Create(run->rec.spec);
  absl::StatusOr<std::vector<TrialRecord>> trials =
      space.ok() ? campaigns_.ListTrials(id) : space.status();
  if (!trials.ok()) {
    reason = trials.status();
  } else {
    run->space = std::move(*space);
    run->names = run->space->names();
    run->max_trials = MaxTrials(run->rec.spec, run->space->free_count());
    run->running_s = run->rec.running_s;
    for (TrialRecord& t : *trials) {
      run->last_seq = std::max(run->last_seq, t.trial.seq());
      if (t.trial.state() == v1::TRIAL_STATE_RUNNING) {
        run->running[t.hash] = std::move(t);
      } else {
        run->finished[t.hash] = std::move(t);
      }
    }
    run->started = static_cast<uint32_t>(run->finished.size() + run->running.size());
    const Box box{run->space->start(), run->space->lower(), run->space->upper()};
    if (PrepareBeds(run) && CheckBedScenarios(run)) {
      reason = RunOptimizer(run->rec.spec.optimizer(), box,
                            [this, run](const std::vector<std::vector<double>>& points) {
                              return EvaluateBatch(run, points);
                            });
    } else {
      reason = std::string();  // shutdown, cancel or run->error decide below
    }
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (shutdown_ || run->cancelled) return;  // stored state stays; a restart replays
  }
  v1::CampaignState state = v1::CAMPAIGN_STATE_SUCCEEDED;
  std::string error;
  std::string stop = run->stop_reason;
  if (!run->error.ok()) {
    state = v1::CAMPAIGN_STATE_FAILED;
    error = std::string(run->error.message());
  } else if (!reason.ok()) {
    state = v1::CAMPAIGN_STATE_FAILED;
    error = std::string(reason.status().message());
  } else if (stop.empty()) {
    stop = *reason;
  }
  absl::Status s = campaigns_.UpdateState(id, state, stop, error, clock_->NowMs());
  if (!s.ok())
    spdlog::error("campaign {}: cannot record its end: {}", id, std::string(s.message()));
  spdlog::info("campaign {} ended: {} {} {}", id, v1::CampaignState_Name(state), stop, error);
  Bump(id);
}

// One trial of a round while it runs: its record and its jobs.
struct CampaignEngine::Pending {
  struct JobRef {
    int experiment;
    std::string id;
    v1::JobState state = v1::JOB_STATE_QUEUED;
  };
  size_t index = 0;  // position in the round
  TrialRecord t;
  std::vector<double> values;
  std::vector<JobRef> jobs;
};

// Ordering rule (docs/campaigns.md "Parallel trials"): the points of a round are taken in the
// order the optimizer gave them; each one not answered from memory becomes the next trial
// (seq) while the budget lasts. So seqs, like the points, do not depend on timing.
std::vector<std::optional<double>> CampaignEngine::EvaluateBatch(
    Run* run, const std::vector<std::vector<double>>& points) {
  std::vector<std::optional<double>> out(points.size());
  std::vector<std::string> hashes;
  std::vector<Pending> pending;
  std::map<std::string, size_t> first;  // hash -> index of its first occurrence in the round
  bool stop = false;
  bool waited_pause = false;
  for (size_t i = 0; i < points.size() && !stop; ++i) {
    const std::string hash = PointHash(points[i]);
    hashes.push_back(hash);
    if (auto it = run->finished.find(hash); it != run->finished.end()) {
      out[i] = it->second.trial.objective();
      continue;
    }
    if (!first.emplace(hash, i).second) continue;  // the same point twice in one round
    Pending p;
    p.index = i;
    p.values = run->space->Values(points[i]);
    if (auto it = run->running.find(hash); it != run->running.end()) {
      p.t = std::move(it->second);  // running when the coordinator stopped: re-attach
      run->running.erase(it);
    } else {
      std::unique_lock<std::mutex> lock(mu_);
      if (shutdown_ || run->cancelled) break;
      if (run->started >= run->max_trials) {
        run->stop_reason = "max_evaluations";
        break;
      }
      const double wall = run->rec.spec.stop().max_wall_time_s();
      if (wall > 0 && run->running_s >= wall) {
        run->stop_reason = "max_wall_time";
        break;
      }
      if (!waited_pause) {  // once per round, before its first new trial: rounds start whole
        cv_.wait(lock, [&] { return shutdown_ || run->cancelled || !run->paused; });
        waited_pause = true;
        if (shutdown_ || run->cancelled) break;
      }
      lock.unlock();
      if (!NewTrial(run, hash, p.values, &p.t)) break;
    }
    if (!Dispatch(run, &p)) {
      stop = true;
      break;
    }
    pending.push_back(std::move(p));
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (!pending.empty() && !WaitJobs(run, &pending))
    return std::vector<std::optional<double>>(points.size());
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t k = 0; k < pending.size(); ++k) {
    // The round's wall time counts once towards the campaign's running time.
    std::optional<double> v = Score(run, &pending[k], k == 0 ? elapsed : 0.0);
    if (!v) return std::vector<std::optional<double>>(points.size());
    out[pending[k].index] = v;
  }
  for (size_t i = 0; i < hashes.size(); ++i) {
    if (out[i]) continue;
    if (auto it = first.find(hashes[i]); it != first.end()) out[i] = out[it->second];
  }
  return out;
}

bool CampaignEngine::NewTrial(Run* run, const std::string& hash, const std::vector<double>& values,
                              TrialRecord* t) {
  const uint32_t seq = ++run->last_seq;
  ++run->started;
  t->hash = hash;
  t->trial.set_id(absl::StrCat(run->rec.id, "/t", seq));
  t->trial.set_campaign_id(run->rec.id);
  t->trial.set_seq(seq);
  t->trial.set_state(v1::TRIAL_STATE_RUNNING);
  for (size_t i = 0; i < values.size(); ++i) {
    v1::ParameterValue* p = t->trial.add_params();
    p->set_name(run->names[i]);
    p->set_value(values[i]);
  }
  const int64_t now = clock_->NowMs();
  t->trial.set_created_unix_ms(now);
  t->trial.set_updated_unix_ms(now);
  if (absl::Status s = campaigns_.InsertTrial(*t, run->names, now); !s.ok()) {
    run->error = s;
    return false;
  }
  Bump(run->rec.id);
  return true;
}

// Jobs are submitted with idempotency keys, so a re-attached trial finds the ones it had.
bool CampaignEngine::Dispatch(Run* run, Pending* p) {
  const v1::CampaignSpec& spec = run->rec.spec;
  std::vector<CampaignStore::JobLink> links;
  for (int e = 0; e < spec.experiments_size(); ++e) {
    const v1::CampaignExperiment& ce = spec.experiments(e);
    for (int r = 0; r < ReplicateCount(ce); ++r) {
      const std::string bed = ce.has_beds() ? run->beds[e][r] : std::string();
      absl::StatusOr<v1::SimulationSpec> sim = BuildScenario(ce, *run->space, p->values, r, bed);
      if (!sim.ok()) {
        run->error = sim.status();
        return false;
      }
      NewJob job;
      job.name = absl::StrCat(p->t.trial.id(), "/", ce.experiment().id(), "/", r);
      job.campaign_id = run->rec.id;
      job.requirements = run->rec.requirements;
      job.max_attempts = spec.max_attempts();
      job.idempotency_key = job.name;
      job.spec_blob = sim->SerializeAsString();
      absl::StatusOr<JobRecord> rec = queue_->Submit(std::move(job));
      if (!rec.ok()) {
        run->error = rec.status();
        return false;
      }
      p->jobs.push_back(Pending::JobRef{e, rec->id, rec->state});
      links.push_back({ce.experiment().id(), static_cast<uint32_t>(r), rec->id});
    }
  }
  if (absl::Status s = campaigns_.LinkJobs(p->t.trial.id(), links); !s.ok()) {
    run->error = s;
    return false;
  }
  return true;
}

bool CampaignEngine::PrepareBeds(Run* run) {
  const v1::CampaignSpec& spec = run->rec.spec;
  const std::string& id = run->rec.id;
  run->beds.assign(spec.experiments_size(), {});
  absl::StatusOr<std::vector<CampaignBedRecord>> rows = beds_.List(id);
  if (!rows.ok()) {
    run->error = rows.status();
    return false;
  }
  std::map<std::pair<std::string, uint32_t>, CampaignBedRecord> known;
  for (CampaignBedRecord& r : *rows) known[{r.experiment_id, r.replicate}] = std::move(r);
  struct Slot {
    int experiment;
    CampaignBedRecord rec;
  };
  std::vector<Slot> slots;
  std::map<std::string, size_t> first_of_recipe;  // spec hash -> the slot that prepares it
  Pending prep;                                   // the preparation jobs, waited for as a trial's
  for (int e = 0; e < spec.experiments_size(); ++e) {
    const v1::CampaignExperiment& ce = spec.experiments(e);
    if (!ce.has_beds()) continue;
    const int n = ReplicateCount(ce);
    run->beds[e].resize(n);
    for (int r = 0; r < n; ++r) {
      const v1::BedSpec recipe = BedRecipe(ce.beds(), r);
      CampaignBedRecord rec;
      if (auto it = known.find({ce.experiment().id(), static_cast<uint32_t>(r)});
          it != known.end()) {
        rec = it->second;
      } else {
        rec.campaign_id = id;
        rec.experiment_id = ce.experiment().id();
        rec.replicate = static_cast<uint32_t>(r);
        rec.seed = recipe.seed();
        rec.spec_sha256 = BedSpecHash(recipe);
      }
      auto same = first_of_recipe.find(rec.spec_sha256);
      if (rec.bed_sha256.empty() && same != first_of_recipe.end()) {
        // The same recipe twice in this campaign (e.g. two probe speeds on one set of beds):
        // it shares the first slot's job or bed.
        const CampaignBedRecord& f = slots[same->second].rec;
        rec.job_id = f.job_id;
        rec.bed_sha256 = f.bed_sha256;
        rec.height_m = f.height_m;
      } else if (rec.bed_sha256.empty() && rec.job_id.empty()) {
        absl::StatusOr<std::optional<CampaignBedRecord>> stored = beds_.FindStored(rec.spec_sha256);
        if (!stored.ok()) {
          run->error = stored.status();
          return false;
        }
        if (stored->has_value()) {  // prepared before (another campaign): never again
          rec.bed_sha256 = (*stored)->bed_sha256;
          rec.height_m = (*stored)->height_m;
        } else {
          NewJob job;
          job.name = absl::StrCat(id, "/bed/", ce.experiment().id(), "/", r);
          job.campaign_id = id;
          job.requirements = run->rec.requirements;
          job.max_attempts = spec.max_attempts();
          job.idempotency_key = job.name;  // a replay finds the job it submitted
          v1::SimulationSpec sim;
          *sim.mutable_bed_prepare() = recipe;
          job.spec_blob = sim.SerializeAsString();
          absl::StatusOr<JobRecord> submitted = queue_->Submit(std::move(job));
          if (!submitted.ok()) {
            run->error = submitted.status();
            return false;
          }
          rec.job_id = submitted->id;
          spdlog::info("campaign {}: preparing bed {}/{} (seed {}) as job {}", id,
                       rec.experiment_id, r, rec.seed, rec.job_id);
        }
      }
      if (same == first_of_recipe.end()) {
        first_of_recipe.emplace(rec.spec_sha256, slots.size());
        if (rec.bed_sha256.empty()) prep.jobs.push_back(Pending::JobRef{e, rec.job_id});
      }
      auto row = known.find({rec.experiment_id, rec.replicate});
      const bool changed = row == known.end() || row->second.job_id != rec.job_id ||
                           row->second.bed_sha256 != rec.bed_sha256;
      if (changed) {
        if (absl::Status st = beds_.Put(rec, clock_->NowMs()); !st.ok()) {
          run->error = st;
          return false;
        }
      }
      slots.push_back(Slot{e, std::move(rec)});
    }
  }
  if (!prep.jobs.empty()) {
    std::vector<Pending> waiting(1);
    waiting[0] = std::move(prep);
    if (!WaitJobs(run, &waiting)) return false;
    prep = std::move(waiting[0]);
  }
  // Each preparation job's outcome: its bed's hash and height, or why it failed.
  std::map<std::string, std::pair<std::string, double>> bed_of_job;
  for (const Pending::JobRef& j : prep.jobs) {
    absl::StatusOr<std::optional<JobRecord>> job = store_->FindJob(j.id);
    std::string why;
    if (!job.ok() || !job->has_value()) {
      why = job.ok() ? "the job is missing" : std::string(job.status().message());
    } else if ((*job)->state != v1::JOB_STATE_SUCCEEDED) {
      why = absl::StrCat(v1::JobState_Name((*job)->state), ": ", (*job)->error);
    } else {
      absl::StatusOr<StoredResult> stored = store_->GetResult(j.id);
      v1::SimulationResult result;
      if (!stored.ok() || !result.ParseFromString(stored->result_blob)) {
        why = "its result cannot be read";
      } else if (result.bed_sha256().empty()) {
        why = "its result names no bed file";
      } else {
        absl::StatusOr<bool> file =
            beds_.JobFileRecorded(j.id, kBedJobFileName, result.bed_sha256());
        if (!file.ok()) {
          run->error = file.status();
          return false;
        }
        if (*file) {
          bed_of_job[j.id] = {result.bed_sha256(), result.bed().height_max_m()};
        } else {
          why = absl::StrCat("its bed file ", result.bed_sha256(), " is not stored");
        }
      }
    }
    if (!why.empty()) {
      for (const Slot& sl : slots) {
        if (sl.rec.job_id != j.id) continue;
        run->error = absl::FailedPreconditionError(absl::StrCat(
            "spec.experiments[", sl.experiment, "].beds: preparation of configuration ",
            sl.rec.replicate, " (seed ", sl.rec.seed, ") failed for good: job ", j.id, " ", why));
        break;
      }
      return false;
    }
  }
  for (Slot& sl : slots) {
    if (sl.rec.bed_sha256.empty()) {
      auto done = bed_of_job.find(sl.rec.job_id);
      if (done == bed_of_job.end()) {  // not reachable: every slot without a bed has a job
        run->error = absl::InternalError(absl::StrCat("bed ", sl.rec.experiment_id, "/",
                                                      sl.rec.replicate, ": no preparation job"));
        return false;
      }
      sl.rec.bed_sha256 = done->second.first;
      sl.rec.height_m = done->second.second;
      if (absl::Status st = beds_.Put(sl.rec, clock_->NowMs()); !st.ok()) {
        run->error = st;
        return false;
      }
    }
    run->beds[sl.experiment][sl.rec.replicate] = sl.rec.bed_sha256;
  }
  return true;
}

bool CampaignEngine::CheckBedScenarios(Run* run) {
  const v1::CampaignSpec& spec = run->rec.spec;
  const std::pair<const char*, const std::vector<double>*> corners[] = {
      {"start", &run->space->start()},
      {"lower corner", &run->space->lower()},
      {"upper corner", &run->space->upper()}};
  for (int e = 0; e < spec.experiments_size(); ++e) {
    const v1::CampaignExperiment& ce = spec.experiments(e);
    if (!ce.has_beds()) continue;
    for (size_t r = 0; r < run->beds[e].size(); ++r) {
      const std::string& sha = run->beds[e][r];
      absl::StatusOr<std::optional<Artifact>> art = store_->GetArtifact(sha);
      if (!art.ok() || !art->has_value()) {
        run->error = art.ok() ? absl::NotFoundError(absl::StrCat("bed ", sha, " is not stored"))
                              : art.status();
        return false;
      }
      absl::StatusOr<v1::Bed> bed = ParseBedFile((*art)->bytes, absl::StrCat("bed ", sha));
      if (!bed.ok()) {
        run->error = bed.status();
        return false;
      }
      for (const auto& [where, u] : corners) {
        absl::StatusOr<v1::SimulationSpec> sim =
            BuildScenario(ce, *run->space, run->space->Values(*u), static_cast<int>(r), sha);
        absl::Status st = sim.status();
        if (st.ok()) {
          absl::StatusOr<v1::SimulationSpec> merged = MergeBed(*sim, *bed, sha);
          st = merged.ok() ? ValidateSpec(*merged) : merged.status();
        }
        if (!st.ok()) {
          run->error =
              absl::Status(st.code(), absl::StrCat("spec.experiments[", e, "].scenario.",
                                                   st.message(), " (compacting bed configuration ",
                                                   r, " at the ", where, " of the parameters)"));
          return false;
        }
      }
    }
  }
  return true;
}

// Waits for every job of the round's trials to be final (committed rows). False: shutdown or
// cancel (then the unfinished jobs are cancelled).
bool CampaignEngine::WaitJobs(Run* run, std::vector<Pending>* pending) {
  while (true) {
    bool all = true;
    for (Pending& p : *pending) {
      for (Pending::JobRef& j : p.jobs) {
        if (Terminal(j.state)) continue;
        absl::StatusOr<std::optional<JobRecord>> rec = store_->FindJob(j.id);
        if (rec.ok() && rec->has_value()) j.state = (*rec)->state;
        all = all && Terminal(j.state);
      }
    }
    if (all) return true;
    bool cancel = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (shutdown_) return false;
      cancel = run->cancelled;
      if (!cancel) {
        cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_ms),
                     [&] { return shutdown_ || run->cancelled; });
      }
    }
    if (cancel) {
      for (const Pending& p : *pending) {
        for (const Pending::JobRef& j : p.jobs) {
          if (!Terminal(j.state)) (void)queue_->Cancel(j.id);
        }
      }
      return false;
    }
  }
}

// Scores a trial whose jobs are final: replicate curves averaged on the experiment's grid,
// then R² (physics.md §4); records it in one transaction.
std::optional<double> CampaignEngine::Score(Run* run, Pending* p, double add_running_s) {
  const v1::CampaignSpec& spec = run->rec.spec;
  TrialRecord& t = p->t;
  std::vector<Term> terms;
  std::vector<double> weights;
  bool penalised = false;
  t.trial.clear_scores();
  t.trial.clear_job_ids();
  for (int e = 0; e < spec.experiments_size(); ++e) {
    const v1::Experiment& x = spec.experiments(e).experiment();
    std::vector<Curve> curves;
    bool ok = true;
    for (const Pending::JobRef& j : p->jobs) {
      if (j.experiment != e) continue;
      t.trial.add_job_ids(j.id);
      if (j.state != v1::JOB_STATE_SUCCEEDED) {
        ok = false;
        continue;
      }
      absl::StatusOr<StoredResult> stored = store_->GetResult(j.id);
      v1::SimulationResult result;
      if (!stored.ok() || !result.ParseFromString(stored->result_blob)) {
        ok = false;
        continue;
      }
      Curve c = SimulatedCurve(result, x.kind());
      if (c.x.empty()) ok = false;
      curves.push_back(std::move(c));
    }
    std::optional<v1::SimulatedCurve> mean;
    if (ok && !curves.empty()) {
      mean = AverageOnGrid(curves, std::vector<double>(x.curve().x().begin(), x.curve().x().end()));
    }
    Term term = ExperimentTerm(spec.objective(), x.curve(), mean ? &*mean : nullptr);
    penalised = penalised || term.penalised;
    v1::ExperimentScore* sc = t.trial.add_scores();
    sc->set_experiment_id(x.id());
    sc->set_r2(term.r2);
    sc->set_term(term.value);
    sc->set_penalised(term.penalised);
    terms.push_back(term);
    weights.push_back(x.weight());
  }
  const double objective = WeightedSum(terms, weights);
  t.trial.set_objective(objective);
  t.trial.set_state(penalised ? v1::TRIAL_STATE_PENALISED : v1::TRIAL_STATE_SUCCEEDED);
  const int64_t now = clock_->NowMs();
  t.trial.set_updated_unix_ms(now);
  if (absl::Status s = campaigns_.RecordTrial(t, run->names, add_running_s, now); !s.ok()) {
    run->error = s;
    return std::nullopt;
  }
  run->running_s += add_running_s;
  spdlog::info("campaign {} trial {}: objective {:.6g}{}", run->rec.id, t.trial.seq(), objective,
               penalised ? " (penalised)" : "");
  const std::string hash = t.hash;
  run->finished[hash] = std::move(t);
  Bump(run->rec.id);
  return objective;
}

absl::StatusOr<v1::Campaign> CampaignEngine::ToProto(const CampaignRecord& rec, bool with_spec) {
  v1::Campaign c;
  c.set_id(rec.id);
  c.set_name(rec.name);
  c.set_state(rec.state);
  if (with_spec) *c.mutable_spec() = rec.spec;
  c.set_stop_reason(rec.stop_reason);
  c.set_error(rec.error);
  c.set_created_unix_ms(rec.created_ms);
  c.set_updated_unix_ms(rec.updated_ms);
  absl::StatusOr<ParameterSpace> space = ParameterSpace::Create(rec.spec);
  if (space.ok()) c.set_max_trials(MaxTrials(rec.spec, space->free_count()));
  absl::StatusOr<CampaignSummary> sum = campaigns_.Summarize(rec.id);
  if (!sum.ok()) return sum.status();
  c.set_trials(sum->trials);
  c.set_failed_trials(sum->penalised);
  c.set_mean_job_wall_s(sum->mean_job_wall_s);
  if (sum->best) {
    c.set_best_trial_id(sum->best->trial.id());
    c.set_best_objective(sum->best->trial.objective());
    *c.mutable_best() = sum->best->trial.params();
  }
  return c;
}

absl::StatusOr<v1::Campaign> CampaignEngine::Get(const std::string& id, bool with_spec) {
  absl::StatusOr<std::optional<CampaignRecord>> rec = campaigns_.GetCampaign(id);
  if (!rec.ok()) return rec.status();
  if (!rec->has_value())
    return absl::NotFoundError(absl::StrCat("id: campaign '", id, "' not found"));
  return ToProto(**rec, with_spec);
}

absl::StatusOr<std::vector<v1::Campaign>> CampaignEngine::List() {
  absl::StatusOr<std::vector<CampaignRecord>> recs = campaigns_.ListCampaigns();
  if (!recs.ok()) return recs.status();
  std::vector<v1::Campaign> out;
  for (const CampaignRecord& r : *recs) {
    absl::StatusOr<v1::Campaign> c = ToProto(r, false);
    if (!c.ok()) return c.status();
    out.push_back(std::move(*c));
  }
  return out;
}

absl::StatusOr<v1::Campaign> CampaignEngine::SetState(const std::string& id,
                                                      v1::CampaignState from_a,
                                                      v1::CampaignState from_b,
                                                      v1::CampaignState to) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    absl::StatusOr<std::optional<CampaignRecord>> rec = campaigns_.GetCampaign(id);
    if (!rec.ok()) return rec.status();
    if (!rec->has_value())
      return absl::NotFoundError(absl::StrCat("id: campaign '", id, "' not found"));
    const v1::CampaignState cur = (*rec)->state;
    const bool final = cur == v1::CAMPAIGN_STATE_SUCCEEDED || cur == v1::CAMPAIGN_STATE_FAILED ||
                       cur == v1::CAMPAIGN_STATE_CANCELLED;
    if (final) {
      if (to != v1::CAMPAIGN_STATE_CANCELLED) {
        return absl::FailedPreconditionError(
            absl::StrCat("id: campaign '", id, "' has ended (", v1::CampaignState_Name(cur), ")"));
      }
    } else if (cur == from_a || cur == from_b) {
      absl::Status s = campaigns_.UpdateState(
          id, to, to == v1::CAMPAIGN_STATE_CANCELLED ? "cancelled" : "", "", clock_->NowMs());
      if (!s.ok()) return s;
      if (auto it = runs_.find(id); it != runs_.end()) {
        it->second->paused = to == v1::CAMPAIGN_STATE_PAUSED;
        it->second->cancelled = to == v1::CAMPAIGN_STATE_CANCELLED;
      }
      ++versions_[id];
    }
  }
  cv_.notify_all();
  return Get(id, false);
}

absl::StatusOr<v1::Campaign> CampaignEngine::Pause(const std::string& id) {
  return SetState(id, v1::CAMPAIGN_STATE_RUNNING, v1::CAMPAIGN_STATE_RUNNING,
                  v1::CAMPAIGN_STATE_PAUSED);
}
absl::StatusOr<v1::Campaign> CampaignEngine::Resume(const std::string& id) {
  return SetState(id, v1::CAMPAIGN_STATE_PAUSED, v1::CAMPAIGN_STATE_PAUSED,
                  v1::CAMPAIGN_STATE_RUNNING);
}
absl::StatusOr<v1::Campaign> CampaignEngine::Cancel(const std::string& id) {
  return SetState(id, v1::CAMPAIGN_STATE_RUNNING, v1::CAMPAIGN_STATE_PAUSED,
                  v1::CAMPAIGN_STATE_CANCELLED);
}

absl::StatusOr<std::vector<v1::Trial>> CampaignEngine::ListTrials(const std::string& campaign_id,
                                                                  uint32_t after_seq) {
  absl::StatusOr<std::optional<CampaignRecord>> rec = campaigns_.GetCampaign(campaign_id);
  if (!rec.ok()) return rec.status();
  if (!rec->has_value()) {
    return absl::NotFoundError(absl::StrCat("campaign_id: campaign '", campaign_id, "' not found"));
  }
  absl::StatusOr<std::vector<TrialRecord>> trials = campaigns_.ListTrials(campaign_id, after_seq);
  if (!trials.ok()) return trials.status();
  std::vector<v1::Trial> out;
  for (TrialRecord& t : *trials) out.push_back(std::move(t.trial));
  return out;
}

absl::StatusOr<v1::Trial> CampaignEngine::GetTrial(const std::string& trial_id) {
  absl::StatusOr<std::optional<TrialRecord>> t = campaigns_.GetTrial(trial_id);
  if (!t.ok()) return t.status();
  if (!t->has_value())
    return absl::NotFoundError(absl::StrCat("id: trial '", trial_id, "' not found"));
  v1::Trial trial = (*t)->trial;
  absl::StatusOr<std::optional<CampaignRecord>> rec = campaigns_.GetCampaign(trial.campaign_id());
  if (!rec.ok()) return rec.status();
  if (!rec->has_value()) return absl::NotFoundError("campaign of the trial not found");
  absl::StatusOr<std::vector<CampaignStore::JobLink>> links = campaigns_.TrialJobs(trial_id);
  if (!links.ok()) return links.status();
  for (const v1::CampaignExperiment& ce : (*rec)->spec.experiments()) {
    const v1::Experiment& x = ce.experiment();
    std::vector<Curve> curves;
    bool ok = true;
    for (const CampaignStore::JobLink& l : *links) {
      if (l.experiment_id != x.id()) continue;
      absl::StatusOr<StoredResult> stored = store_->GetResult(l.job_id);
      v1::SimulationResult result;
      if (!stored.ok() || !result.ParseFromString(stored->result_blob)) {
        ok = false;
        break;
      }
      curves.push_back(SimulatedCurve(result, x.kind()));
      if (curves.back().x.empty()) ok = false;
    }
    if (!ok || curves.empty()) continue;
    v1::SimulatedCurve c =
        AverageOnGrid(curves, std::vector<double>(x.curve().x().begin(), x.curve().x().end()));
    c.set_experiment_id(x.id());
    *trial.add_curves() = std::move(c);
  }
  return trial;
}

}  // namespace bpmcal::server::campaign
