// CalibrationService's campaign RPCs: thin handlers over server/campaign (validation at the
// edge, then the engine). Errors are mapped in status_map only.
#include <chrono>

#include "absl/strings/str_cat.h"
#include "common/formats/validate.h"
#include "server/campaign/bed_configs.h"
#include "server/campaign/parameter_space.h"
#include "server/campaign/spec_check.h"
#include "server/service/admission.h"
#include "server/service/calibration_service.h"
#include "server/service/status_map.h"
#include "server/service/validate.h"

namespace bpmcal::server {
namespace {

bool Final(v1::CampaignState s) {
  return s == v1::CAMPAIGN_STATE_SUCCEEDED || s == v1::CAMPAIGN_STATE_FAILED ||
         s == v1::CAMPAIGN_STATE_CANCELLED;
}

// The solver's rules on every experiment's scenario at the start and at both corners of the
// box, so a campaign cannot fail later on values its own bounds allow.
absl::Status ValidateScenarios(const v1::CampaignSpec& spec) {
  absl::StatusOr<campaign::ParameterSpace> space = campaign::ParameterSpace::Create(spec);
  if (!space.ok()) return space.status();
  for (const std::vector<double>* u : {&space->start(), &space->lower(), &space->upper()}) {
    const std::vector<double> values = space->Values(*u);
    for (int e = 0; e < spec.experiments_size(); ++e) {
      for (int r = 0; r < campaign::ReplicateCount(spec.experiments(e)); ++r) {
        absl::StatusOr<v1::SimulationSpec> sim =
            campaign::BuildScenario(spec.experiments(e), *space, values, r);
        if (!sim.ok()) return sim.status();
        const std::string at = absl::StrCat("spec.experiments[", e, "].scenario.");
        // A bed experiment's compaction is held to what can be known before its beds exist;
        // each job's merged spec passes ValidateSpec when it runs.
        if (spec.experiments(e).has_beds()) {
          absl::Status s = ValidateBedCompactionTemplate(*sim);
          if (!s.ok()) return absl::Status(s.code(), absl::StrCat(at, s.message()));
          break;  // the configurations differ only in their beds
        }
        absl::Status s = ValidateSimulationSpec(*sim, at);
        if (!s.ok()) return s;
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

// The one admission preamble (admission.h), then: campaigns need the engine.
#define BPMCAL_CAMPAIGN_PREAMBLE()                                            \
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);                    \
  if (!admit.ok()) return admit.status();                                     \
  if (campaigns_ == nullptr) {                                                \
    return ToGrpcStatus(absl::UnavailableError("campaigns are not enabled")); \
  }

grpc::Status CalibrationServiceImpl::CreateCampaign(grpc::ServerContext* ctx,
                                                    const v1::CreateCampaignRequest* req,
                                                    v1::CreateCampaignResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckKnownEnums(*req));
  if (!req->has_spec()) return ToGrpcStatus(absl::InvalidArgumentError("spec: required"));
  v1::CampaignSpec spec = req->spec();
  campaign::FillBedScenes(&spec);  // stored as filled: the engine and replay see one spec
  BPMCAL_RETURN_IF_ERROR(campaign::ValidateCampaignSpec(spec));
  BPMCAL_RETURN_IF_ERROR(ValidateScenarios(spec));
  absl::StatusOr<std::string> id = campaigns_->Create(spec, req->requirements());
  BPMCAL_RETURN_IF_ERROR(id.status());
  absl::StatusOr<v1::Campaign> c = campaigns_->Get(*id, true);
  BPMCAL_RETURN_IF_ERROR(c.status());
  *resp->mutable_campaign() = std::move(*c);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::GetCampaign(grpc::ServerContext* ctx,
                                                 const v1::GetCampaignRequest* req,
                                                 v1::GetCampaignResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  absl::StatusOr<v1::Campaign> c = campaigns_->Get(req->id(), true);
  BPMCAL_RETURN_IF_ERROR(c.status());
  *resp->mutable_campaign() = std::move(*c);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListCampaigns(grpc::ServerContext* ctx,
                                                   const v1::ListCampaignsRequest*,
                                                   v1::ListCampaignsResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  absl::StatusOr<std::vector<v1::Campaign>> list = campaigns_->List();
  BPMCAL_RETURN_IF_ERROR(list.status());
  for (v1::Campaign& c : *list) *resp->add_campaigns() = std::move(c);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::WatchCampaign(grpc::ServerContext* ctx,
                                                   const v1::WatchCampaignRequest* req,
                                                   grpc::ServerWriter<v1::CampaignEvent>* writer) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  uint64_t seen = 0;
  uint32_t last_seq = 0;
  bool first = true;
  while (!ctx->IsCancelled()) {
    // Wake at least every second to notice a client that went away.
    const uint64_t v = campaigns_->WaitChange(
        req->id(), seen, first ? std::chrono::milliseconds(0) : std::chrono::milliseconds(1000));
    if (campaigns_->IsShutdown()) {
      return ToGrpcStatus(absl::UnavailableError("coordinator shutting down"));
    }
    if (!first && v == seen) continue;
    seen = v;
    first = false;
    v1::CampaignEvent event;
    absl::StatusOr<v1::Campaign> c = campaigns_->Get(req->id(), false);
    BPMCAL_RETURN_IF_ERROR(c.status());
    absl::StatusOr<std::vector<v1::Trial>> trials = campaigns_->ListTrials(req->id(), last_seq);
    BPMCAL_RETURN_IF_ERROR(trials.status());
    for (v1::Trial& t : *trials) {
      if (t.state() == v1::TRIAL_STATE_RUNNING) break;  // trials finish in seq order
      last_seq = t.seq();
      *event.add_trials() = std::move(t);
    }
    const bool done = Final(c->state());
    *event.mutable_campaign() = std::move(*c);
    if (!writer->Write(event)) return grpc::Status::OK;  // client gone
    if (done) return grpc::Status::OK;
  }
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::PauseCampaign(grpc::ServerContext* ctx,
                                                   const v1::PauseCampaignRequest* req,
                                                   v1::PauseCampaignResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  absl::StatusOr<v1::Campaign> c = campaigns_->Pause(req->id());
  BPMCAL_RETURN_IF_ERROR(c.status());
  *resp->mutable_campaign() = std::move(*c);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ResumeCampaign(grpc::ServerContext* ctx,
                                                    const v1::ResumeCampaignRequest* req,
                                                    v1::ResumeCampaignResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  absl::StatusOr<v1::Campaign> c = campaigns_->Resume(req->id());
  BPMCAL_RETURN_IF_ERROR(c.status());
  *resp->mutable_campaign() = std::move(*c);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::CancelCampaign(grpc::ServerContext* ctx,
                                                    const v1::CancelCampaignRequest* req,
                                                    v1::CancelCampaignResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  absl::StatusOr<v1::Campaign> c = campaigns_->Cancel(req->id());
  BPMCAL_RETURN_IF_ERROR(c.status());
  *resp->mutable_campaign() = std::move(*c);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListTrials(grpc::ServerContext* ctx,
                                                const v1::ListTrialsRequest* req,
                                                v1::ListTrialsResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->campaign_id(), "campaign_id", true));
  absl::StatusOr<std::vector<v1::Trial>> trials =
      campaigns_->ListTrials(req->campaign_id(), req->after_seq());
  BPMCAL_RETURN_IF_ERROR(trials.status());
  for (v1::Trial& t : *trials) *resp->add_trials() = std::move(t);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::GetTrial(grpc::ServerContext* ctx,
                                              const v1::GetTrialRequest* req,
                                              v1::GetTrialResponse* resp) {
  BPMCAL_CAMPAIGN_PREAMBLE();
  if (req->id().empty() || req->id().size() > 200) {
    return ToGrpcStatus(absl::InvalidArgumentError("id: \"<campaign id>/t<seq>\" required"));
  }
  absl::StatusOr<v1::Trial> t = campaigns_->GetTrial(req->id());
  BPMCAL_RETURN_IF_ERROR(t.status());
  *resp->mutable_trial() = std::move(*t);
  return grpc::Status::OK;
}

}  // namespace bpmcal::server
