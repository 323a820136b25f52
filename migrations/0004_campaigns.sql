-- Calibration campaigns (issue 10; docs/campaigns.md "Reading the database").
-- The coordinator's campaign engine is the only writer. One transaction per trial record.
-- campaigns.status: running | paused | succeeded | failed | cancelled.
-- trials.status: running | succeeded | penalised.

ALTER TABLE campaigns ADD COLUMN requirements BLOB;              -- bpmcal.v1.JobRequirements
ALTER TABLE campaigns ADD COLUMN stop_reason TEXT NOT NULL DEFAULT '';
ALTER TABLE campaigns ADD COLUMN error TEXT NOT NULL DEFAULT '';
ALTER TABLE campaigns ADD COLUMN running_s REAL NOT NULL DEFAULT 0; -- summed over restarts
ALTER TABLE campaigns ADD COLUMN param_names TEXT NOT NULL DEFAULT '[]';  -- JSON array

-- experiments.id is "<campaign id>/<experiment id>"; name is the experiment id.
ALTER TABLE experiments ADD COLUMN kind TEXT NOT NULL DEFAULT 'single-bead';  -- or 'bed'
ALTER TABLE experiments ADD COLUMN weight REAL NOT NULL DEFAULT 1;
ALTER TABLE experiments ADD COLUMN content_hash TEXT NOT NULL DEFAULT '';
ALTER TABLE experiments ADD COLUMN experiment BLOB;              -- bpmcal.v1.Experiment

-- The curve the objective compares with (x: displacement [m] or strain; mean/std: N or Pa).
CREATE TABLE experiment_points (
  experiment_id TEXT NOT NULL REFERENCES experiments(id),
  idx           INTEGER NOT NULL,
  x             REAL NOT NULL,
  mean          REAL NOT NULL,
  std           REAL NOT NULL,
  PRIMARY KEY (experiment_id, idx)
) WITHOUT ROWID;

-- Raw instrument points of each repetition after start detection (SI).
CREATE TABLE experiment_raw_points (
  experiment_id   TEXT NOT NULL REFERENCES experiments(id),
  repetition      INTEGER NOT NULL,
  idx             INTEGER NOT NULL,
  time_s          REAL NOT NULL,
  displacement_m  REAL NOT NULL,
  force_n         REAL NOT NULL,
  PRIMARY KEY (experiment_id, repetition, idx)
) WITHOUT ROWID;

ALTER TABLE trials ADD COLUMN trial BLOB;                        -- bpmcal.v1.Trial
-- Memoization and replay find a point by its hash; a point is recorded once per campaign.
CREATE UNIQUE INDEX trials_unique_point ON trials (campaign_id, params_hash);

CREATE TABLE trial_jobs (
  trial_id       TEXT NOT NULL REFERENCES trials(id),
  experiment_id  TEXT NOT NULL,      -- the experiment id within the campaign
  replicate      INTEGER NOT NULL,   -- index into the experiment's seeds
  job_id         TEXT NOT NULL REFERENCES jobs(id),
  PRIMARY KEY (trial_id, experiment_id, replicate)
) WITHOUT ROWID;
CREATE INDEX trial_jobs_by_job ON trial_jobs (job_id);

-- One row per trial; parameters as JSON: json_extract(params, '$.E_b'). Each campaign also
-- gets its own view trials_<campaign id with '-' as '_'> with one column per parameter.
CREATE VIEW trials_view AS
SELECT t.campaign_id, t.seq, t.id AS trial_id, t.status, t.objective, t.params, t.r2,
       datetime(t.created_ms / 1000, 'unixepoch') AS created_utc,
       round((t.updated_ms - t.created_ms) / 1000.0, 3) AS wall_s
FROM trials t;

-- The best finished trial of each campaign (lowest objective, first reached on ties).
CREATE VIEW best_trials_view AS
SELECT t.campaign_id, t.seq, t.id AS trial_id, t.objective, t.params, t.r2
FROM trials t
WHERE t.status <> 'running'
  AND t.seq = (SELECT t2.seq FROM trials t2
               WHERE t2.campaign_id = t.campaign_id AND t2.status <> 'running'
               ORDER BY t2.objective, t2.seq LIMIT 1);

CREATE VIEW campaigns_view AS
SELECT c.id, c.name, c.status, c.stop_reason, c.error,
       (SELECT count(*) FROM trials t WHERE t.campaign_id = c.id AND t.status <> 'running')
         AS trials,
       b.seq AS best_seq, b.objective AS best_objective, b.params AS best_params,
       round(c.running_s, 1) AS running_s,
       datetime(c.created_ms / 1000, 'unixepoch') AS created_utc
FROM campaigns c LEFT JOIN best_trials_view b ON b.campaign_id = c.id;

-- Simulated curve points of every job of every trial.
CREATE VIEW trial_curves_view AS
SELECT t.campaign_id, t.seq, tj.experiment_id, tj.replicate, cp.idx, cp.time_s,
       cp.displacement_m, cp.piston_force_n, cp.strain, cp.stress_pa
FROM trial_jobs tj JOIN trials t ON t.id = tj.trial_id
JOIN curve_points cp ON cp.job_id = tj.job_id;

CREATE VIEW experiment_points_view AS
SELECT e.campaign_id, e.name AS experiment_id, e.kind, p.idx, p.x, p.mean, p.std
FROM experiments e JOIN experiment_points p ON p.experiment_id = e.id;
