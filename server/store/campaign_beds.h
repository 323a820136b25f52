// The prepared beds of campaigns' bed experiments: table campaign_beds of
// migrations/0009_campaign_beds.sql over SqliteStore (docs/campaigns.md "Bed experiments").
// Writes are durable, one transaction per call; reads use the read-only connections.
// Thread-safe; `store` must outlive this.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/store/sqlite_store.h"

namespace bpmcal::server {

struct CampaignBedRecord {
  std::string campaign_id;
  std::string experiment_id;
  uint32_t replicate = 0;   // configuration index
  uint64_t seed = 0;        // BedSpec.seed of the configuration
  std::string spec_sha256;  // BedSpecHash of its recipe
  std::string job_id;       // bed-prepare job; "" = none (a stored bed was reused)
  std::string bed_sha256;   // "" until the bed file is stored
  double height_m = 0;      // H0 once prepared
};

class CampaignBedStore {
 public:
  explicit CampaignBedStore(SqliteStore* store) : store_(store) {}

  // The campaign's rows, by experiment id and replicate.
  absl::StatusOr<std::vector<CampaignBedRecord>> List(const std::string& campaign_id);
  // Inserts the row or updates its job, bed and height (the key and recipe never change).
  absl::Status Put(const CampaignBedRecord& r, int64_t now_ms);
  // A bed already stored for recipe `spec_sha256` (any campaign) whose artifact is present:
  // its bed_sha256 and height in a record (only those two set), or nullopt.
  absl::StatusOr<std::optional<CampaignBedRecord>> FindStored(const std::string& spec_sha256);
  // Whether job `job_id`'s recorded attempt (the lease whose result was recorded) stored the
  // job file `name` with hash `sha256`, and the artifact is present.
  absl::StatusOr<bool> JobFileRecorded(const std::string& job_id, const std::string& name,
                                       const std::string& sha256);

 private:
  SqliteStore* const store_;
};

}  // namespace bpmcal::server
