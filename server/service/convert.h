// Domain records -> wire messages. Pure functions.
#pragma once

#include "bpmcal/v1/service.pb.h"
#include "server/queue/job_queue.h"
#include "server/store/records.h"

namespace bpmcal::server {

v1::Job ToProto(const JobRecord& job);
v1::WorkerInfo ToProto(const WorkerView& worker);

}  // namespace bpmcal::server
