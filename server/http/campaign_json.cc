#include "server/http/campaign_json.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/campaign/spec_check.h"
#include "server/http/json_writer.h"

namespace bpmcal::server::http {
namespace {

std::string StateWord(v1::CampaignState s) {
  return EnumWord(v1::CampaignState_Name(s), "CAMPAIGN_STATE_");
}

// `c` must carry its spec.
void WriteSummary(JsonWriter& w, const v1::Campaign& c, int64_t workers_alive) {
  const uint32_t planned = PlannedTrials(c.spec(), c.max_trials());
  const double eta_s = EtaSeconds(c, planned, JobsPerTrial(c.spec()), workers_alive);
  w.Field("id", c.id());
  w.Field("name", c.name());
  w.Field("state", StateWord(c.state()));
  w.FieldInt("trials", c.trials());
  w.FieldInt("max_trials", c.max_trials());
  w.FieldInt("planned_trials", planned);
  w.FieldNumber("progress", c.state() == v1::CAMPAIGN_STATE_SUCCEEDED ? 1.0
                            : planned > 0 ? std::min(1.0, double(c.trials()) / planned)
                                          : 0.0);
  w.FieldInt("penalised", c.failed_trials());
  w.Key("best_objective");
  if (c.best_trial_id().empty()) {
    w.Null();
  } else {
    w.Number(c.best_objective());
  }
  w.Field("best_trial_id", c.best_trial_id());
  w.Key("best");
  w.BeginObject();
  for (const v1::ParameterValue& p : c.best()) w.FieldNumber(p.name(), p.value());
  w.EndObject();
  w.Field("stop_reason", c.stop_reason());
  w.Field("error", c.error());
  w.FieldNumber("mean_job_wall_s", c.mean_job_wall_s());
  w.Key("eta_s");
  if (eta_s < 0) {
    w.Null();
  } else {
    w.Number(eta_s);
  }
  w.FieldInt("created_ms", c.created_unix_ms());
  w.FieldInt("updated_ms", c.updated_unix_ms());
}

void WriteSpecParts(JsonWriter& w, const v1::CampaignSpec& spec) {
  w.Key("parameters");
  w.BeginArray();
  for (const v1::Parameter& p : spec.parameters()) {
    w.BeginObject();
    w.Field("name", p.name());
    w.Field("path", p.path());
    w.FieldNumber("lower", p.lower());
    w.FieldNumber("upper", p.upper());
    w.FieldNumber("start", p.start());
    w.Field("scale", p.scale() == v1::PARAMETER_SCALE_LOG ? "log" : "linear");
    w.FieldBool("fixed", p.fixed());
    w.Field("tied_to", p.tied_to());
    w.EndObject();
  }
  w.EndArray();
  w.Key("experiments");
  w.BeginArray();
  for (const v1::CampaignExperiment& ce : spec.experiments()) {
    const v1::Experiment& e = ce.experiment();
    w.BeginObject();
    w.Field("id", e.id());
    w.Field("kind", EnumWord(v1::ExperimentKind_Name(e.kind()), "EXPERIMENT_KIND_"));
    w.FieldNumber("weight", e.weight() == 0 ? 1.0 : e.weight());
    w.NumberArrayOf("x", e.curve().x());
    w.NumberArrayOf("mean", e.curve().mean());
    w.NumberArrayOf("std", e.curve().std());
    w.EndObject();
  }
  w.EndArray();
  w.Field("objective_kind",
          spec.objective().kind() == v1::OBJECTIVE_KIND_RMSE ? "rmse" : "one_minus_r2");
  w.Field("algorithm",
          spec.optimizer().algorithm() == v1::ALGORITHM_UNSPECIFIED
              ? std::string("nelder_mead")
              : EnumWord(v1::Algorithm_Name(spec.optimizer().algorithm()), "ALGORITHM_"));
}

void WriteTrial(JsonWriter& w, const v1::Trial& t, double best_so_far) {
  const bool finished = t.state() != v1::TRIAL_STATE_RUNNING;
  w.BeginObject();
  w.FieldInt("seq", t.seq());
  w.Field("id", t.id());
  w.Field("state", EnumWord(v1::TrialState_Name(t.state()), "TRIAL_STATE_"));
  w.Key("objective");
  finished ? w.Number(t.objective()) : w.Null();
  w.FieldNumber("best_so_far", best_so_far);  // NaN -> null before the first finished trial
  w.Key("params");
  w.BeginObject();
  for (const v1::ParameterValue& p : t.params()) w.FieldNumber(p.name(), p.value());
  w.EndObject();
  w.Key("r2");
  w.BeginObject();
  for (const v1::ExperimentScore& s : t.scores()) {
    w.FieldNumber(s.experiment_id(), s.penalised() ? std::nan("") : s.r2());
  }
  w.EndObject();
  w.FieldBool("penalised", t.state() == v1::TRIAL_STATE_PENALISED);
  w.FieldNumber("wall_s", (t.updated_unix_ms() - t.created_unix_ms()) / 1000.0);
  w.Key("job_ids");
  w.BeginArray();
  for (const std::string& j : t.job_ids()) w.String(j);
  w.EndArray();
  w.EndObject();
}

void WriteCurves(JsonWriter& w, const v1::Trial& t) {
  w.Key("curves");
  w.BeginArray();
  for (const v1::SimulatedCurve& sc : t.curves()) {
    w.BeginObject();
    w.Field("experiment_id", sc.experiment_id());
    w.NumberArrayOf("x", sc.x());
    w.NumberArrayOf("mean", sc.mean());
    w.NumberArrayOf("std", sc.std());
    w.EndObject();
  }
  w.EndArray();
}

}  // namespace

std::string EnumWord(const std::string& value_name, const std::string& prefix) {
  std::string s = value_name;
  if (absl::StartsWith(s, prefix)) s = s.substr(prefix.size());
  return absl::AsciiStrToLower(s);
}

int JobsPerTrial(const v1::CampaignSpec& spec) {
  int n = 0;
  for (const v1::CampaignExperiment& e : spec.experiments()) {
    n += campaign::ReplicateCount(e);  // seeds, or a bed experiment's configurations
  }
  return n;
}

uint32_t PlannedTrials(const v1::CampaignSpec& spec, uint32_t max_trials) {
  uint64_t design = max_trials;
  if (spec.optimizer().algorithm() == v1::ALGORITHM_GRID) {
    design = 1;
    for (const v1::Parameter& p : spec.parameters()) {
      if (p.fixed() || !p.tied_to().empty()) continue;
      design = std::min<uint64_t>(design * spec.optimizer().grid_points(), max_trials);
    }
  } else if (spec.optimizer().algorithm() == v1::ALGORITHM_LHS) {
    design = spec.optimizer().samples();
  }
  return static_cast<uint32_t>(std::min<uint64_t>(design, max_trials));
}

double EtaSeconds(const v1::Campaign& c, uint32_t planned, int jobs_per_trial,
                  int64_t workers_alive) {
  if (c.state() != v1::CAMPAIGN_STATE_RUNNING || !(c.mean_job_wall_s() > 0) || workers_alive <= 0 ||
      jobs_per_trial <= 0) {
    return -1;
  }
  const int64_t left = std::max<int64_t>(0, int64_t(planned) - c.trials());
  const int64_t rounds = (jobs_per_trial + workers_alive - 1) / workers_alive;
  return double(left) * double(rounds) * c.mean_job_wall_s();
}

absl::StatusOr<std::string> CampaignsJson(campaign::CampaignEngine& engine, int64_t workers_alive) {
  absl::StatusOr<std::vector<v1::Campaign>> list = engine.List();
  if (!list.ok()) return list.status();
  JsonWriter w;
  w.BeginObject();
  w.Key("campaigns");
  w.BeginArray();
  for (const v1::Campaign& brief : *list) {
    // With its spec (the list leaves it out): planned trials and jobs per trial need it.
    absl::StatusOr<v1::Campaign> full = engine.Get(brief.id(), true);
    if (!full.ok()) return full.status();
    w.BeginObject();
    WriteSummary(w, *full, workers_alive);
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  return w.str();
}

absl::StatusOr<std::string> CampaignJson(campaign::CampaignEngine& engine, const std::string& id,
                                         int64_t workers_alive) {
  absl::StatusOr<v1::Campaign> c = engine.Get(id, true);
  if (!c.ok()) return c.status();
  absl::StatusOr<std::vector<v1::Trial>> trials = engine.ListTrials(id, 0);
  if (!trials.ok()) return trials.status();
  std::optional<v1::Trial> best;
  if (!c->best_trial_id().empty()) {
    absl::StatusOr<v1::Trial> b = engine.GetTrial(c->best_trial_id());
    if (!b.ok()) return b.status();
    best = std::move(*b);
  }
  JsonWriter w;
  w.BeginObject();
  w.Key("campaign");
  w.BeginObject();
  WriteSummary(w, *c, workers_alive);
  WriteSpecParts(w, c->spec());
  w.EndObject();
  w.Key("trials");
  w.BeginArray();
  double best_so_far = std::nan("");
  for (const v1::Trial& t : *trials) {
    if (t.state() != v1::TRIAL_STATE_RUNNING &&
        (std::isnan(best_so_far) || t.objective() < best_so_far)) {
      best_so_far = t.objective();
    }
    WriteTrial(w, t, best_so_far);
  }
  w.EndArray();
  w.Key("best");
  if (!best) {
    w.Null();
  } else {
    w.BeginObject();
    w.Field("trial_id", best->id());
    w.FieldInt("seq", best->seq());
    w.FieldNumber("objective", best->objective());
    w.Key("params");
    w.BeginObject();
    for (const v1::ParameterValue& p : best->params()) w.FieldNumber(p.name(), p.value());
    w.EndObject();
    WriteCurves(w, *best);
    w.EndObject();
  }
  w.EndObject();
  return w.str();
}

absl::StatusOr<std::string> TrialJson(campaign::CampaignEngine& engine, const std::string& id,
                                      uint32_t seq) {
  absl::StatusOr<v1::Trial> t = engine.GetTrial(absl::StrCat(id, "/t", seq));
  if (!t.ok()) return t.status();
  JsonWriter w;
  w.BeginObject();
  w.Key("trial");
  WriteTrial(w, *t, std::nan(""));
  WriteCurves(w, *t);
  w.EndObject();
  return w.str();
}

}  // namespace bpmcal::server::http
