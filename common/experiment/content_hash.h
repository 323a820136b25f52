// The content hash of an imported experiment: sha256 (lower-case hex) of a canonical byte
// serialization of its repetitions and curve, so that two imports of the same data with the
// same options give the same hash, on any machine and protobuf version.
#pragma once

#include <string>

#include "bpmcal/v1/experiment.pb.h"

namespace bpmcal::experiment {

// Serialization (all integers and doubles little-endian, doubles as their IEEE-754 bits):
//   "bpmcal.experiment.v1", u64 repetition count, then per repetition u32 start_index and the
//   arrays time_s, displacement_m, force_n; then the arrays x, mean, std of the curve; an array
//   is its u64 length followed by its values. The kind, units and file names are not hashed:
//   they shape the numbers (strain vs displacement) or only label them.
std::string CanonicalBytes(const v1::Experiment& experiment);

// sha256 hex of CanonicalBytes(experiment) (64 characters). Thread-safe.
std::string ContentHash(const v1::Experiment& experiment);

}  // namespace bpmcal::experiment
