-- Views for people reading the database in the sqlite3 shell, e.g.
--   sqlite3 -box bpmcal.db 'SELECT * FROM jobs_view ORDER BY seq DESC LIMIT 20'

CREATE VIEW jobs_view AS
SELECT j.id, j.seq, j.name,
       CASE j.state WHEN 1 THEN 'QUEUED' WHEN 2 THEN 'LEASED' WHEN 3 THEN 'SUCCEEDED'
                    WHEN 4 THEN 'FAILED' WHEN 5 THEN 'CANCELLED' ELSE 'UNKNOWN' END AS state,
       CASE j.req_backend WHEN 0 THEN 'any' WHEN 1 THEN 'cpu' WHEN 2 THEN 'cuda' ELSE '?' END
         AS backend,
       j.attempts, j.max_attempts, j.lease_owner AS worker, j.cancel_requested, j.error,
       datetime(j.created_ms / 1000, 'unixepoch') AS created_utc,
       datetime(j.updated_ms / 1000, 'unixepoch') AS updated_utc,
       datetime(j.lease_expires_ms / 1000, 'unixepoch') AS lease_expires_utc,
       r.steps, r.wall_time_s, r.model_time_s,
       CASE r.stop_reason WHEN 1 THEN 'force' WHEN 2 THEN 'displacement' WHEN 3 THEN 'strain'
                          WHEN 4 THEN 'time' WHEN 5 THEN 'cancelled' ELSE NULL END AS stop_reason
FROM jobs j LEFT JOIN results r ON r.job_id = j.id;

CREATE VIEW workers_view AS
SELECT id, hostname,
       datetime(registered_ms / 1000, 'unixepoch') AS registered_utc,
       datetime(last_seen_ms / 1000, 'unixepoch') AS last_seen_utc,
       (SELECT count(*) FROM jobs j WHERE j.lease_owner = w.id AND j.state = 2) AS leased_jobs,
       (SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id
         WHERE j.lease_owner = w.id) AS completed_jobs
FROM workers w;

CREATE VIEW events_view AS
SELECT id, datetime(time_ms / 1000, 'unixepoch') AS time_utc, kind, job_id, worker_id, lease_id,
       message
FROM events;

-- The dispatcher loads live jobs at start-up; results are looked up by job.
CREATE INDEX jobs_by_owner ON jobs (lease_owner, state);
