// INTERIM: a prepared protobuf scene (explicit particles, bonds, walls) resolved into a batch
// member, with the same resolution as CpuSystem::Create. To be replaced by a plain copy from the
// backend seam's SystemSpec (which resolves the scene once for every backend) when it lands.
//
// Contract: `scene` has passed ValidateSpec/ValidateScene (INVALID_ARGUMENT where a bad index
// is detected here). Units SI. Thread-safe (pure function).
#pragma once

#include "absl/status/statusor.h"
#include "bpmcal/v1/scene.pb.h"
#include "solver/backend/cuda/batch.h"

namespace bpmcal::cuda {

struct MemberRunOptions {
  double time_step_s = 0.0;     // Δt > 0
  double skin_m = 0.0;          // Verlet skin > 0 [m]
  Vec3 domain_min, domain_max;  // divergence box [m]
};

absl::StatusOr<BatchMemberInput> MemberFromScene(const v1::Scene& scene,
                                                 const MemberRunOptions& options);

}  // namespace bpmcal::cuda
