// `bpmcal campaign ...`: calibration campaigns over CalibrationService (docs/campaigns.md).
#pragma once

#include <memory>
#include <ostream>

#include <grpcpp/grpcpp.h>
#include "client/cli_args.h"

namespace bpmcal::client {

// args.positional[0] is the subcommand (submit, list, show, watch, pause, resume, cancel,
// trials, best, export, plot). Returns the exit code (client/exit_codes.h); for submit --wait
// and watch: 0 when the campaign SUCCEEDED, 4 FAILED, 5 CANCELLED. Blocking; never throws.
int RunCampaignCommand(const CliArgs& args, std::shared_ptr<grpc::Channel> channel,
                       std::ostream& out, std::ostream& err);

}  // namespace bpmcal::client
