// The optimizer's coordinates of a campaign: free parameters in spec order, log10 for log
// scale; fixed and tied parameters are filled in when a point is turned into values.
// Thread safety: immutable after Create; const methods may be called concurrently.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal::server::campaign {

class ParameterSpace {
 public:
  // Validates spec.parameters (INVALID_ARGUMENT "spec.parameters[i].<field>: reason"): names
  // unique and [A-Za-z0-9_]+, finite numbers, lower < upper, start inside the bounds, log scale
  // bounds > 0, tied_to naming an untied other parameter, and every path resolving to a
  // floating-point field of every experiment's scenario. At least one free parameter.
  static absl::StatusOr<ParameterSpace> Create(const v1::CampaignSpec& spec);

  size_t free_count() const { return free_.size(); }
  // Optimizer coordinates of the start and the bounds (log10 for log parameters).
  const std::vector<double>& start() const { return start_u_; }
  const std::vector<double>& lower() const { return lower_u_; }
  const std::vector<double>& upper() const { return upper_u_; }
  // Names of all parameters, spec order.
  const std::vector<std::string>& names() const { return names_; }

  // Values (SI) of all parameters in spec order for optimizer point `u` (size free_count()).
  std::vector<double> Values(const std::vector<double>& u) const;
  // Optimizer point of the values of the free parameters (inverse of Values on them).
  std::vector<double> ToU(const std::vector<double>& free_values) const;

  // Writes `values` (from Values) into `spec` at the parameters' paths.
  absl::Status Apply(const std::vector<double>& values, v1::SimulationSpec* spec) const;

 private:
  struct Param {
    std::string path;
    bool log = false;
    int free_index = -1;  // index into u, or -1
    int source = -1;      // tied: index of the parameter whose value it takes
    double fixed_value = 0;
  };
  std::vector<Param> params_;
  std::vector<int> free_;  // parameter index of each free coordinate
  std::vector<std::string> names_;
  std::vector<double> start_u_, lower_u_, upper_u_;
};

// fminsearch's initial simplex steps (MATLAB fminsearch: vertex i is x0 with component i
// multiplied by 1.05, or set to 0.00025 where it is 0): dx_i = 0.05 x0_i, or 0.00025 for
// x0_i = 0. NLopt's Nelder–Mead builds vertex i as x0 + dx_i e_i, the same simplex.
std::vector<double> FminsearchInitialStep(const std::vector<double>& x0);

}  // namespace bpmcal::server::campaign
