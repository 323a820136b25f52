#include "server/store/campaign_store.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"

namespace bpmcal::server {
namespace {

#define CS_ASSIGN(var, expr)                    \
  auto var##_or = (expr);                       \
  if (!var##_or.ok()) return var##_or.status(); \
  auto& var = *var##_or
#define CS_RETURN_IF_ERROR(expr)                       \
  do {                                                 \
    if (absl::Status s_ = (expr); !s_.ok()) return s_; \
  } while (0)

const char* CampaignStateText(v1::CampaignState s) {
  switch (s) {
    case v1::CAMPAIGN_STATE_PAUSED:
      return "paused";
    case v1::CAMPAIGN_STATE_SUCCEEDED:
      return "succeeded";
    case v1::CAMPAIGN_STATE_FAILED:
      return "failed";
    case v1::CAMPAIGN_STATE_CANCELLED:
      return "cancelled";
    default:
      return "running";
  }
}
v1::CampaignState CampaignStateFromText(const std::string& s) {
  if (s == "paused") return v1::CAMPAIGN_STATE_PAUSED;
  if (s == "succeeded") return v1::CAMPAIGN_STATE_SUCCEEDED;
  if (s == "failed") return v1::CAMPAIGN_STATE_FAILED;
  if (s == "cancelled") return v1::CAMPAIGN_STATE_CANCELLED;
  return v1::CAMPAIGN_STATE_RUNNING;
}
const char* TrialStateText(v1::TrialState s) {
  switch (s) {
    case v1::TRIAL_STATE_SUCCEEDED:
      return "succeeded";
    case v1::TRIAL_STATE_PENALISED:
      return "penalised";
    default:
      return "running";
  }
}

// JSON number that reads back to the same double; null for NaN/inf (JSON has neither).
std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  return absl::StrFormat("%.17g", v);
}

std::string ParamsJson(const v1::Trial& t) {
  std::string out = "{";
  for (int i = 0; i < t.params_size(); ++i) {
    absl::StrAppend(&out, i ? "," : "", "\"", t.params(i).name(),
                    "\":", JsonNumber(t.params(i).value()));
  }
  return out + "}";
}

std::string R2Json(const v1::Trial& t) {
  std::string out = "{";
  for (int i = 0; i < t.scores_size(); ++i) {
    absl::StrAppend(&out, i ? "," : "", "\"", t.scores(i).experiment_id(),
                    "\":", JsonNumber(t.scores(i).r2()));
  }
  return out + "}";
}

const char* kTrialColumns = "trial, params_hash";

absl::StatusOr<TrialRecord> TrialFromRow(const Statement& st) {
  TrialRecord r;
  if (!r.trial.ParseFromString(st.ColumnBlob(0)))
    return absl::DataLossError("trial blob does not parse");
  r.hash = st.ColumnText(1);
  return r;
}

const char* kCampaignColumns =
    "id, name, status, spec, requirements, stop_reason, error, running_s, created_ms, updated_ms";

absl::StatusOr<CampaignRecord> CampaignFromRow(const Statement& st) {
  CampaignRecord c;
  c.id = st.ColumnText(0);
  c.name = st.ColumnText(1);
  c.state = CampaignStateFromText(st.ColumnText(2));
  if (!c.spec.ParseFromString(st.ColumnBlob(3)) ||
      !c.requirements.ParseFromString(st.ColumnBlob(4))) {
    return absl::DataLossError(absl::StrCat("campaign ", c.id, ": stored spec does not parse"));
  }
  c.stop_reason = st.ColumnText(5);
  c.error = st.ColumnText(6);
  c.running_s = st.ColumnDouble(7);
  c.created_ms = st.ColumnInt(8);
  c.updated_ms = st.ColumnInt(9);
  return c;
}

// SQL identifier quoting for the generated view's column names (parameter names are
// [A-Za-z0-9_]+, checked at validation; quoting keeps names such as "order" legal).
std::string QuoteIdent(const std::string& s) {
  return absl::StrCat("\"", absl::StrReplaceAll(s, {{"\"", "\"\""}}), "\"");
}

}  // namespace

std::string TrialsViewName(const std::string& campaign_id) {
  std::string out = "trials_";
  for (char c : campaign_id) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

absl::Status CampaignStore::Write(std::function<absl::Status(sqlite3*)> fn) {
  WriteBatch batch;
  batch.durability = Durability::kDurable;
  batch.mutations.push_back(SqlMutation{std::move(fn)});
  return store_->Submit(std::move(batch)).get();
}

absl::Status CampaignStore::CreateCampaign(const CampaignRecord& c,
                                           const std::vector<std::string>& param_names) {
  return Write([&](sqlite3* db) -> absl::Status {
    {
      CS_ASSIGN(st, Statement::Prepare(db, "SELECT 1 FROM campaigns WHERE id = ?"));
      st.Bind(1, c.id);
      CS_ASSIGN(row, st.Step());
      if (row) return absl::AlreadyExistsError(absl::StrCat("campaign ", c.id, " exists"));
    }
    std::string names = "[";
    for (size_t i = 0; i < param_names.size(); ++i) {
      absl::StrAppend(&names, i ? "," : "", "\"", param_names[i], "\"");
    }
    names += "]";
    CS_ASSIGN(ins, Statement::Prepare(
                       db,
                       "INSERT INTO campaigns (id, name, status, spec, optimizer, requirements, "
                       "created_ms, updated_ms, param_names) VALUES (?,?,?,?,?,?,?,?,?)"));
    ins.Bind(1, c.id).Bind(2, c.name).Bind(3, std::string_view(CampaignStateText(c.state)));
    ins.BindBlob(4, c.spec.SerializeAsString());
    ins.Bind(5, std::string_view(v1::Algorithm_Name(c.spec.optimizer().algorithm())));
    ins.BindBlob(6, c.requirements.SerializeAsString());
    ins.Bind(7, c.created_ms).Bind(8, c.created_ms).Bind(9, names);
    CS_RETURN_IF_ERROR(ins.Run());
    CS_ASSIGN(exp, Statement::Prepare(
                       db,
                       "INSERT INTO experiments (id, campaign_id, name, curve, created_ms, kind, "
                       "weight, content_hash, experiment) VALUES (?,?,?,?,?,?,?,?,?)"));
    CS_ASSIGN(pt, Statement::Prepare(db, "INSERT INTO experiment_points VALUES (?,?,?,?,?)"));
    CS_ASSIGN(raw,
              Statement::Prepare(db, "INSERT INTO experiment_raw_points VALUES (?,?,?,?,?,?)"));
    for (const v1::CampaignExperiment& ce : c.spec.experiments()) {
      const v1::Experiment& e = ce.experiment();
      const std::string key = absl::StrCat(c.id, "/", e.id());
      exp.Bind(1, key).Bind(2, c.id).Bind(3, e.id()).BindBlob(4, e.curve().SerializeAsString());
      exp.Bind(5, c.created_ms);
      exp.Bind(6, std::string_view(e.kind() == v1::EXPERIMENT_KIND_BED ? "bed" : "single-bead"));
      exp.Bind(7, e.weight() != 0 ? e.weight() : 1.0).Bind(8, e.content_hash());
      exp.BindBlob(9, e.SerializeAsString());
      CS_RETURN_IF_ERROR(exp.Run());
      const v1::ExperimentCurve& cv = e.curve();
      for (int k = 0; k < cv.x_size(); ++k) {
        pt.Bind(1, key).Bind(2, int64_t{k}).Bind(3, cv.x(k)).Bind(4, cv.mean(k));
        pt.Bind(5, k < cv.std_size() ? cv.std(k) : 0.0);
        CS_RETURN_IF_ERROR(pt.Run());
      }
      for (int r = 0; r < e.repetitions_size(); ++r) {
        const v1::Repetition& rep = e.repetitions(r);
        const int n = std::min({rep.time_s_size(), rep.displacement_m_size(), rep.force_n_size()});
        for (int k = 0; k < n; ++k) {
          raw.Bind(1, key).Bind(2, int64_t{r}).Bind(3, int64_t{k}).Bind(4, rep.time_s(k));
          raw.Bind(5, rep.displacement_m(k)).Bind(6, rep.force_n(k));
          CS_RETURN_IF_ERROR(raw.Run());
        }
      }
    }
    // One column per parameter, read from the params JSON.
    std::string view =
        absl::StrCat("CREATE VIEW ", TrialsViewName(c.id), " AS SELECT seq, status, objective");
    for (const std::string& n : param_names) {
      absl::StrAppend(&view, ", json_extract(params, '$.", n, "') AS ", QuoteIdent(n));
    }
    for (const v1::CampaignExperiment& ce : c.spec.experiments()) {
      absl::StrAppend(&view, ", json_extract(r2, '$.\"", ce.experiment().id(), "\"') AS ",
                      QuoteIdent("r2_" + ce.experiment().id()));
    }
    absl::StrAppend(&view, " FROM trials WHERE campaign_id = '", c.id, "'");
    return Exec(db, view.c_str());
  });
}

absl::Status CampaignStore::UpdateState(const std::string& id, v1::CampaignState state,
                                        const std::string& stop_reason, const std::string& error,
                                        int64_t now_ms) {
  return Write([=](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db,
                                     "UPDATE campaigns SET status = ?, stop_reason = ?, error = ?, "
                                     "updated_ms = ? WHERE id = ?"));
    st.Bind(1, std::string_view(CampaignStateText(state))).Bind(2, stop_reason).Bind(3, error);
    st.Bind(4, now_ms).Bind(5, id);
    CS_RETURN_IF_ERROR(st.Run());
    if (sqlite3_changes(db) != 1) return absl::NotFoundError(absl::StrCat("campaign ", id));
    return absl::OkStatus();
  });
}

absl::Status CampaignStore::InsertTrial(const TrialRecord& t, const std::vector<std::string>&,
                                        int64_t now_ms) {
  return Write([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(
        st, Statement::Prepare(
                db,
                "INSERT INTO trials (id, campaign_id, seq, params, params_hash, objective, "
                "r2, status, created_ms, updated_ms, trial) VALUES (?,?,?,?,?,NULL,NULL,?,?,?,?)"));
    st.Bind(1, t.trial.id()).Bind(2, t.trial.campaign_id()).Bind(3, int64_t{t.trial.seq()});
    st.Bind(4, ParamsJson(t.trial)).Bind(5, t.hash);
    st.Bind(6, std::string_view(TrialStateText(t.trial.state()))).Bind(7, now_ms).Bind(8, now_ms);
    st.BindBlob(9, t.trial.SerializeAsString());
    return st.Run();
  });
}

absl::Status CampaignStore::LinkJobs(const std::string& trial_id,
                                     const std::vector<JobLink>& links) {
  return Write([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db, "INSERT OR IGNORE INTO trial_jobs VALUES (?,?,?,?)"));
    CS_ASSIGN(job,
              Statement::Prepare(db, "UPDATE jobs SET trial_id = ?, replicate = ? WHERE id = ?"));
    for (const JobLink& l : links) {
      st.Bind(1, trial_id).Bind(2, l.experiment_id).Bind(3, int64_t{l.replicate}).Bind(4, l.job_id);
      CS_RETURN_IF_ERROR(st.Run());
      job.Bind(1, trial_id).Bind(2, int64_t{l.replicate}).Bind(3, l.job_id);
      CS_RETURN_IF_ERROR(job.Run());
    }
    return absl::OkStatus();
  });
}

absl::Status CampaignStore::RecordTrial(const TrialRecord& t, const std::vector<std::string>&,
                                        double add_running_s, int64_t now_ms) {
  return Write([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db,
                                     "UPDATE trials SET objective = ?, r2 = ?, status = ?, "
                                     "updated_ms = ?, trial = ? WHERE id = ?"));
    st.Bind(1, t.trial.objective()).Bind(2, R2Json(t.trial));
    st.Bind(3, std::string_view(TrialStateText(t.trial.state()))).Bind(4, now_ms);
    st.BindBlob(5, t.trial.SerializeAsString()).Bind(6, t.trial.id());
    CS_RETURN_IF_ERROR(st.Run());
    if (sqlite3_changes(db) != 1) return absl::NotFoundError(absl::StrCat("trial ", t.trial.id()));
    CS_ASSIGN(c,
              Statement::Prepare(db,
                                 "UPDATE campaigns SET running_s = running_s + ?, updated_ms = ?, "
                                 "best_trial_id = (SELECT trial_id FROM best_trials_view WHERE "
                                 "campaign_id = ?3) WHERE id = ?3"));
    c.Bind(1, add_running_s).Bind(2, now_ms).Bind(3, t.trial.campaign_id());
    return c.Run();
  });
}

absl::StatusOr<std::optional<CampaignRecord>> CampaignStore::GetCampaign(const std::string& id) {
  std::optional<CampaignRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(
        st,
        Statement::Prepare(
            db, absl::StrCat("SELECT ", kCampaignColumns, " FROM campaigns WHERE id = ?").c_str()));
    st.Bind(1, id);
    CS_ASSIGN(row, st.Step());
    if (!row) return absl::OkStatus();
    CS_ASSIGN(c, CampaignFromRow(st));
    out = std::move(c);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<std::vector<CampaignRecord>> CampaignStore::ListCampaigns() {
  std::vector<CampaignRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db, absl::StrCat("SELECT ", kCampaignColumns,
                                                      " FROM campaigns ORDER BY created_ms DESC, "
                                                      "rowid DESC")
                                             .c_str()));
    while (true) {
      CS_ASSIGN(row, st.Step());
      if (!row) break;
      CS_ASSIGN(c, CampaignFromRow(st));
      out.push_back(std::move(c));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<std::vector<std::string>> CampaignStore::UnfinishedCampaignIds() {
  std::vector<std::string> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db,
                                     "SELECT id FROM campaigns WHERE status IN ('running', "
                                     "'paused') ORDER BY created_ms, rowid"));
    while (true) {
      CS_ASSIGN(row, st.Step());
      if (!row) break;
      out.push_back(st.ColumnText(0));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<int64_t> CampaignStore::MaxCampaignNumber() {
  int64_t out = 0;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db,
                                     "SELECT coalesce(max(CAST(substr(id, 10) AS INTEGER)), 0) "
                                     "FROM campaigns WHERE id LIKE 'campaign-%'"));
    CS_ASSIGN(row, st.Step());
    if (row) out = st.ColumnInt(0);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<std::vector<TrialRecord>> CampaignStore::ListTrials(const std::string& campaign_id,
                                                                   uint32_t after_seq) {
  std::vector<TrialRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db, absl::StrCat("SELECT ", kTrialColumns,
                                                      " FROM trials WHERE campaign_id = ? AND "
                                                      "seq > ? ORDER BY seq")
                                             .c_str()));
    st.Bind(1, campaign_id).Bind(2, int64_t{after_seq});
    while (true) {
      CS_ASSIGN(row, st.Step());
      if (!row) break;
      CS_ASSIGN(t, TrialFromRow(st));
      out.push_back(std::move(t));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<std::optional<TrialRecord>> CampaignStore::GetTrial(const std::string& trial_id) {
  std::optional<TrialRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st,
              Statement::Prepare(
                  db, absl::StrCat("SELECT ", kTrialColumns, " FROM trials WHERE id = ?").c_str()));
    st.Bind(1, trial_id);
    CS_ASSIGN(row, st.Step());
    if (!row) return absl::OkStatus();
    CS_ASSIGN(t, TrialFromRow(st));
    out = std::move(t);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<std::vector<CampaignStore::JobLink>> CampaignStore::TrialJobs(
    const std::string& trial_id) {
  std::vector<JobLink> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CS_ASSIGN(st, Statement::Prepare(db,
                                     "SELECT experiment_id, replicate, job_id FROM trial_jobs "
                                     "WHERE trial_id = ? ORDER BY experiment_id, replicate"));
    st.Bind(1, trial_id);
    while (true) {
      CS_ASSIGN(row, st.Step());
      if (!row) break;
      out.push_back(
          JobLink{st.ColumnText(0), static_cast<uint32_t>(st.ColumnInt(1)), st.ColumnText(2)});
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<CampaignSummary> CampaignStore::Summarize(const std::string& campaign_id) {
  CampaignSummary out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    {
      CS_ASSIGN(st,
                Statement::Prepare(db,
                                   "SELECT count(*), coalesce(sum(status = 'penalised'), 0) "
                                   "FROM trials WHERE campaign_id = ? AND status <> 'running'"));
      st.Bind(1, campaign_id);
      CS_ASSIGN(row, st.Step());
      if (row) {
        out.trials = static_cast<uint32_t>(st.ColumnInt(0));
        out.penalised = static_cast<uint32_t>(st.ColumnInt(1));
      }
    }
    {
      CS_ASSIGN(st,
                Statement::Prepare(db,
                                   "SELECT t.trial, t.params_hash FROM best_trials_view b "
                                   "JOIN trials t ON t.id = b.trial_id WHERE b.campaign_id = ?"));
      st.Bind(1, campaign_id);
      CS_ASSIGN(row, st.Step());
      if (row) {
        CS_ASSIGN(t, TrialFromRow(st));
        out.best = std::move(t);
      }
    }
    {
      CS_ASSIGN(st, Statement::Prepare(db,
                                       "SELECT coalesce(avg(r.wall_time_s), 0) FROM results r JOIN "
                                       "jobs j ON j.id = r.job_id WHERE j.campaign_id = ?"));
      st.Bind(1, campaign_id);
      CS_ASSIGN(row, st.Step());
      if (row) out.mean_job_wall_s = st.ColumnDouble(0);
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

}  // namespace bpmcal::server
