// Human-readable and JSON renderings of jobs and workers for the bpmcal CLI. Pure functions.
#pragma once

#include <string>

#include "bpmcal/v1/service.pb.h"
#include "google/protobuf/message.h"

namespace bpmcal::client {

// "QUEUED", "LEASED", ... (the enum name without the JOB_STATE_ prefix).
std::string StateName(v1::JobState state);

// Parses "queued" / "QUEUED" / "JOB_STATE_QUEUED" (case-insensitive). false when unknown.
bool ParseState(const std::string& text, v1::JobState* state);

// One progress line: a bar of `bar_width` cells filled by progress.fraction (clamped to
// [0, 1]), the percentage, the state, model time and steps/s, e.g.
// "[#####-----]  50.0% LEASED t=1.000e-03 s 2.0e+04 steps/s".
std::string ProgressLine(const v1::Job& job, int bar_width);

// Tables with a header line; columns separated by two spaces.
std::string JobsTable(const v1::ListJobsResponse& jobs);
std::string WorkersTable(const v1::ListWorkersResponse& workers);
// "key: value" lines of one job.
std::string JobDetail(const v1::Job& job);

// Protobuf JSON (lowerCamelCase names, indented, default values printed), newline-terminated.
std::string ToJson(const google::protobuf::Message& message);

}  // namespace bpmcal::client
