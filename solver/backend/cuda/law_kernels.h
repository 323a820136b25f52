// Batched evaluation of the model laws on a CUDA device: the same BPMCAL_HD functions the CPU
// backend calls (solver/model/), compiled by nvcc. Used by the CPU-vs-CUDA agreement tests and
// as the first building block of the CUDA backend.
//
// Contract: host-callable; every pointer is a host array of `n` elements (copied to and from
// the device inside the call). Returns cudaSuccess or the first CUDA error (e.g.
// cudaErrorNoDevice when no GPU is present). Not thread-safe with respect to the same arrays.
#pragma once

#include <cstddef>

#include "solver/model/bond.h"
#include "solver/model/contact.h"

namespace bpmcal::cuda {

// Returns the number of CUDA devices (0 when there is no driver or no device).
int DeviceCount();

// loads[k] = HertzMindlinContact(params, kin[k], dt, &springs[k]); springs updated in place.
int EvaluateContacts(const ContactParams& params, const ContactKinematics* kin, Vec3* springs,
                     ContactLoads* loads, std::size_t n, double dt);

// loads[k] = BeamBond(params, shape[k], x_i[k], x_j[k], v_i[k], v_j[k], w_i[k], w_j[k], dt,
// &history[k]); history updated in place.
struct BondInput {
  BondShape shape;
  Vec3 x_i, x_j, v_i, v_j, w_i, w_j;
};
int EvaluateBonds(const BondParams& params, const BondInput* in, BondHistory* history,
                  BondLoads* loads, std::size_t n, double dt);

}  // namespace bpmcal::cuda
