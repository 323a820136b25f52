#include "server/service/convert.h"

namespace bpmcal::server {

v1::Job ToProto(const JobRecord& j) {
  v1::Job out;
  out.set_id(j.id);
  out.set_state(j.state);
  out.set_name(j.name);
  *out.mutable_requirements() = j.requirements;
  out.set_attempts(j.attempts);
  out.set_max_attempts(j.max_attempts);
  out.set_worker_id(j.worker_id);
  out.set_error(j.error);
  *out.mutable_progress() = j.progress;
  out.set_created_unix_ms(j.created_ms);
  out.set_updated_unix_ms(j.updated_ms);
  out.set_lease_expires_unix_ms(j.lease_expires_ms);
  out.set_cancel_requested(j.cancel_requested);
  out.set_campaign_id(j.campaign_id);
  return out;
}

v1::WorkerInfo ToProto(const WorkerView& w) {
  v1::WorkerInfo out;
  out.set_id(w.worker.id);
  out.set_hostname(w.worker.hostname);
  *out.mutable_capabilities() = w.worker.capabilities;
  out.set_registered_unix_ms(w.worker.registered_ms);
  out.set_last_seen_unix_ms(w.worker.last_seen_ms);
  for (const std::string& id : w.job_ids) out.add_job_ids(id);
  out.set_alive(w.alive);
  out.set_stopped(w.stopped);
  return out;
}

}  // namespace bpmcal::server
