-- bpmcal schema v1. Append-only: never edit a released migration, add 0002_... instead.
-- Times are Unix milliseconds (INTEGER); durations and physical values are SI (REAL).
-- Protobuf blobs are the binary encoding of the bpmcal.v1 message named in the comment.

CREATE TABLE campaigns (
  id            TEXT PRIMARY KEY,
  name          TEXT NOT NULL DEFAULT '',
  status        TEXT NOT NULL DEFAULT 'created',   -- created | running | done | failed | cancelled
  spec          BLOB,                              -- campaign spec (protobuf)
  optimizer     TEXT,                              -- JSON: algorithm, x0, step, bounds, tolerances
  best_trial_id TEXT,
  created_ms    INTEGER NOT NULL,
  updated_ms    INTEGER NOT NULL
);

CREATE TABLE experiments (
  id          TEXT PRIMARY KEY,
  campaign_id TEXT NOT NULL REFERENCES campaigns(id),
  name        TEXT NOT NULL,
  curve       BLOB,          -- mean and std curve points (protobuf)
  created_ms  INTEGER NOT NULL
);

CREATE TABLE trials (
  id          TEXT PRIMARY KEY,
  campaign_id TEXT NOT NULL REFERENCES campaigns(id),
  seq         INTEGER NOT NULL,          -- 1-based objective-call number within the campaign
  params      TEXT NOT NULL,             -- JSON object: parameter name -> value (SI)
  params_hash TEXT NOT NULL,             -- canonical hash of params, for resume-by-replay
  objective   REAL,
  r2          TEXT,                      -- JSON object: experiment -> R^2
  status      TEXT NOT NULL DEFAULT 'pending',
  created_ms  INTEGER NOT NULL,
  updated_ms  INTEGER NOT NULL,
  UNIQUE (campaign_id, seq)
);
CREATE INDEX trials_by_hash ON trials (campaign_id, params_hash);

-- state: bpmcal.v1.JobState numbers (1 QUEUED, 2 LEASED, 3 SUCCEEDED, 4 FAILED, 5 CANCELLED).
CREATE TABLE jobs (
  id                TEXT PRIMARY KEY,
  seq               INTEGER NOT NULL UNIQUE,      -- submission order (FIFO dispatch)
  name              TEXT NOT NULL DEFAULT '',
  campaign_id       TEXT,
  trial_id          TEXT,
  replicate         INTEGER NOT NULL DEFAULT 0,
  spec              BLOB NOT NULL,                -- bpmcal.v1.SimulationSpec
  state             INTEGER NOT NULL,
  req_backend       INTEGER NOT NULL DEFAULT 0,   -- bpmcal.v1.Backend; 0 = any
  req_min_memory    INTEGER NOT NULL DEFAULT 0,   -- bytes
  attempts          INTEGER NOT NULL DEFAULT 0,   -- leases handed out so far
  max_attempts      INTEGER NOT NULL,
  lease_id          TEXT,
  lease_owner       TEXT,                         -- worker id of the current/last lease
  lease_expires_ms  INTEGER,
  cancel_requested  INTEGER NOT NULL DEFAULT 0,
  error             TEXT NOT NULL DEFAULT '',
  progress          BLOB,                         -- bpmcal.v1.JobProgress
  idempotency_key   TEXT UNIQUE,
  created_ms        INTEGER NOT NULL,
  updated_ms        INTEGER NOT NULL
);
CREATE INDEX jobs_by_state ON jobs (state, seq);

CREATE TABLE results (
  job_id        TEXT NOT NULL UNIQUE REFERENCES jobs(id),   -- exactly-once recording
  lease_id      TEXT NOT NULL,
  result        BLOB NOT NULL,        -- bpmcal.v1.SimulationResult
  steps         INTEGER NOT NULL,
  wall_time_s   REAL NOT NULL,
  model_time_s  REAL NOT NULL,
  stop_reason   INTEGER NOT NULL,     -- bpmcal.v1.StopReason
  created_ms    INTEGER NOT NULL
);

CREATE TABLE curve_points (
  job_id          TEXT NOT NULL REFERENCES jobs(id),
  idx             INTEGER NOT NULL,
  time_s          REAL NOT NULL,
  displacement_m  REAL NOT NULL,
  piston_force_n  REAL NOT NULL,
  bottom_force_n  REAL NOT NULL,
  strain          REAL NOT NULL,
  stress_pa       REAL NOT NULL,
  PRIMARY KEY (job_id, idx)
) WITHOUT ROWID;

CREATE TABLE artifacts (
  sha256      TEXT PRIMARY KEY,       -- lower-case hex of the bytes
  kind        TEXT NOT NULL,
  size_bytes  INTEGER NOT NULL,
  bytes       BLOB NOT NULL,
  created_ms  INTEGER NOT NULL
);

CREATE TABLE workers (
  id             TEXT PRIMARY KEY,
  hostname       TEXT NOT NULL DEFAULT '',
  capabilities   BLOB,                -- bpmcal.v1.Capabilities
  registered_ms  INTEGER NOT NULL,
  last_seen_ms   INTEGER NOT NULL
);

CREATE TABLE events (
  id         INTEGER PRIMARY KEY,
  time_ms    INTEGER NOT NULL,
  kind       TEXT NOT NULL,           -- submitted, leased, heartbeat-lost, succeeded, ...
  job_id     TEXT,
  worker_id  TEXT,
  lease_id   TEXT,
  message    TEXT NOT NULL DEFAULT ''
);
CREATE INDEX events_by_job ON events (job_id, id);
