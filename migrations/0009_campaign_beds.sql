-- Prepared beds of campaigns' bed experiments (issue 12; docs/campaigns.md "Bed experiments").
-- One row per (campaign, experiment, configuration); the campaign engine is the only writer.
-- A configuration is prepared once: its bed-prepare job (jobs.spec has bed_prepare) uploads the
-- bed file as an artifact, and every trial's compaction job names that artifact by hash.
CREATE TABLE campaign_beds (
  campaign_id    TEXT NOT NULL REFERENCES campaigns(id),
  experiment_id  TEXT NOT NULL,                      -- the experiment id within the campaign
  replicate      INTEGER NOT NULL,                   -- configuration index 0..N-1
  seed           INTEGER NOT NULL,                   -- BedSpec.seed (uint64 bits as int64)
  spec_sha256    TEXT NOT NULL,                      -- BedSpecHash of the recipe with that seed
  -- Soft links (no REFERENCES, so that pruning old jobs and artifacts of finished campaigns
  -- stays possible; prune keeps the beds of running and paused campaigns):
  job_id         TEXT,                               -- the bed-prepare job; NULL: a stored bed reused
  bed_sha256     TEXT,                               -- artifacts.sha256; NULL until stored
  height_m       REAL,                               -- H0 of the prepared bed (BedFacts.height_max_m)
  created_ms     INTEGER NOT NULL,
  updated_ms     INTEGER NOT NULL,
  PRIMARY KEY (campaign_id, experiment_id, replicate)
) WITHOUT ROWID;
CREATE INDEX campaign_beds_by_spec ON campaign_beds (spec_sha256);

CREATE VIEW campaign_beds_view AS
SELECT b.campaign_id, b.experiment_id, b.replicate, b.seed, b.spec_sha256, b.job_id,
       j.state AS job_state, b.bed_sha256, b.height_m, a.size_bytes AS bed_bytes
FROM campaign_beds b
LEFT JOIN jobs j ON j.id = b.job_id
LEFT JOIN artifacts a ON a.sha256 = b.bed_sha256;
