#include "server/store/campaign_beds.h"

#include "server/store/sqlite_util.h"

namespace bpmcal::server {
namespace {

#define CB_ASSIGN(var, expr)                    \
  auto var##_or = (expr);                       \
  if (!var##_or.ok()) return var##_or.status(); \
  auto& var = *var##_or

}  // namespace

absl::StatusOr<std::vector<CampaignBedRecord>> CampaignBedStore::List(
    const std::string& campaign_id) {
  std::vector<CampaignBedRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CB_ASSIGN(st, Statement::Prepare(
                      db,
                      "SELECT experiment_id, replicate, seed, spec_sha256, job_id, bed_sha256, "
                      "height_m FROM campaign_beds WHERE campaign_id = ? "
                      "ORDER BY experiment_id, replicate"));
    st.Bind(1, campaign_id);
    while (true) {
      CB_ASSIGN(row, st.Step());
      if (!row) break;
      CampaignBedRecord r;
      r.campaign_id = campaign_id;
      r.experiment_id = st.ColumnText(0);
      r.replicate = static_cast<uint32_t>(st.ColumnInt(1));
      r.seed = static_cast<uint64_t>(st.ColumnInt(2));
      r.spec_sha256 = st.ColumnText(3);
      r.job_id = st.ColumnText(4);
      r.bed_sha256 = st.ColumnText(5);
      r.height_m = st.ColumnDouble(6);
      out.push_back(std::move(r));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::Status CampaignBedStore::Put(const CampaignBedRecord& r, int64_t now_ms) {
  WriteBatch batch;
  batch.durability = Durability::kDurable;
  batch.mutations.push_back(SqlMutation{[r, now_ms](sqlite3* db) -> absl::Status {
    CB_ASSIGN(st, Statement::Prepare(
                      db,
                      "INSERT INTO campaign_beds (campaign_id, experiment_id, replicate, seed, "
                      "spec_sha256, job_id, bed_sha256, height_m, created_ms, updated_ms) "
                      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?9) "
                      "ON CONFLICT (campaign_id, experiment_id, replicate) DO UPDATE SET "
                      "job_id = excluded.job_id, bed_sha256 = excluded.bed_sha256, "
                      "height_m = excluded.height_m, updated_ms = excluded.updated_ms"));
    st.Bind(1, r.campaign_id).Bind(2, r.experiment_id).Bind(3, int64_t{r.replicate});
    st.Bind(4, static_cast<int64_t>(r.seed)).Bind(5, r.spec_sha256);
    st.BindTextOrNull(6, r.job_id).BindTextOrNull(7, r.bed_sha256);
    if (r.bed_sha256.empty()) {
      st.BindNull(8);
    } else {
      st.Bind(8, r.height_m);
    }
    st.Bind(9, now_ms);
    return st.Run();
  }});
  return store_->Submit(std::move(batch)).get();
}

absl::StatusOr<std::optional<CampaignBedRecord>> CampaignBedStore::FindStored(
    const std::string& spec_sha256) {
  std::optional<CampaignBedRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CB_ASSIGN(st,
              Statement::Prepare(
                  db,
                  "SELECT b.bed_sha256, b.height_m FROM campaign_beds b JOIN artifacts a "
                  "ON a.sha256 = b.bed_sha256 WHERE b.spec_sha256 = ? "
                  "ORDER BY b.created_ms, b.campaign_id, b.experiment_id, b.replicate LIMIT 1"));
    st.Bind(1, spec_sha256);
    CB_ASSIGN(row, st.Step());
    if (row) {
      CampaignBedRecord r;
      r.bed_sha256 = st.ColumnText(0);
      r.height_m = st.ColumnDouble(1);
      out = std::move(r);
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return out;
}

absl::StatusOr<bool> CampaignBedStore::JobFileRecorded(const std::string& job_id,
                                                       const std::string& name,
                                                       const std::string& sha256) {
  bool found = false;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    CB_ASSIGN(st, Statement::Prepare(
                      db,
                      "SELECT 1 FROM job_artifacts l JOIN results r ON r.job_id = l.job_id AND "
                      "r.lease_id = l.lease_id JOIN artifacts a ON a.sha256 = l.sha256 "
                      "WHERE l.job_id = ? AND l.name = ? AND l.sha256 = ?"));
    st.Bind(1, job_id).Bind(2, name).Bind(3, sha256);
    CB_ASSIGN(row, st.Step());
    found = row;
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return found;
}

}  // namespace bpmcal::server
