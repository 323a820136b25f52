-- jobs_view: show a lease expiry only for a live lease (state 2 = LEASED). A finished or
-- re-queued job keeps its last lease_expires_ms in the table, which read as a pending expiry.
-- (This change was first made by editing 0002_views.sql in place; a database already at
-- version 2 kept the old view. Migrations are append-only, so it lives here.)

DROP VIEW jobs_view;
CREATE VIEW jobs_view AS
SELECT j.id, j.seq, j.name,
       CASE j.state WHEN 1 THEN 'QUEUED' WHEN 2 THEN 'LEASED' WHEN 3 THEN 'SUCCEEDED'
                    WHEN 4 THEN 'FAILED' WHEN 5 THEN 'CANCELLED' ELSE 'UNKNOWN' END AS state,
       CASE j.req_backend WHEN 0 THEN 'any' WHEN 1 THEN 'cpu' WHEN 2 THEN 'cuda' ELSE '?' END
         AS backend,
       j.attempts, j.max_attempts, j.lease_owner AS worker, j.cancel_requested, j.error,
       datetime(j.created_ms / 1000, 'unixepoch') AS created_utc,
       datetime(j.updated_ms / 1000, 'unixepoch') AS updated_utc,
       CASE WHEN j.state = 2 THEN datetime(j.lease_expires_ms / 1000, 'unixepoch') END
         AS lease_expires_utc,  -- only a live lease has an expiry
       r.steps, r.wall_time_s, r.model_time_s,
       CASE r.stop_reason WHEN 1 THEN 'force' WHEN 2 THEN 'displacement' WHEN 3 THEN 'strain'
                          WHEN 4 THEN 'time' WHEN 5 THEN 'cancelled' ELSE NULL END AS stop_reason
FROM jobs j LEFT JOIN results r ON r.job_id = j.id;
