-- Files a job's run produced beside its result (VTK snapshots: names "vtk/<file>"), stored as
-- content-addressed artifacts and linked to the job here. Keyed by lease: an attempt that died
-- mid-upload leaves rows of its own lease only, and readers take the rows of the lease whose
-- result was recorded (results.lease_id).
CREATE TABLE job_artifacts (
  job_id      TEXT NOT NULL REFERENCES jobs(id),
  lease_id    TEXT NOT NULL,
  name        TEXT NOT NULL,              -- relative path, e.g. vtk/particles_000003.vtp
  sha256      TEXT NOT NULL REFERENCES artifacts(sha256),
  created_ms  INTEGER NOT NULL,
  PRIMARY KEY (job_id, lease_id, name)
);
CREATE INDEX job_artifacts_sha256 ON job_artifacts(sha256);
