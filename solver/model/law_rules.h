// The law switches of a scene with nothing left unspecified (physics.md §2.1, §2.4, §2.5):
// plain values every backend takes. Resolved from the proto once, by ResolveLawRules
// (common/formats/scene_laws.h).
#pragma once

#include <cstdint>

#include "solver/model/contact.h"

namespace bpmcal {

// Plane-wall contact rule (physics.md §2.4).
enum class WallSideRule : std::uint8_t {
  kOneSided = 0,  // ξ = r − n·(x − p): a centre pushed past the plane feels a growing force
  kTwoSided =
      1,  // ξ = r − |n·(x − p)| (MUSEN's triangle plates): a centre pushed through slips out
};

// Which bonded pairs also touch (physics.md §2.1); never "unspecified".
enum class BondedContactRule : std::uint8_t {
  kAfterYield = 0,  // contact once the bond is quasi-broken or removed (paper; default)
  kNever = 1,       // no contact while the bond exists (MUSEN CONNECTED_PP_CONTACT NO)
  kAlways = 2,      // bond and contact together (MUSEN default)
};

// Default of Scene.overlap_warning_ratio (physics.md §2.4).
inline constexpr double kDefaultOverlapWarningRatio = 0.5;

// Every rule of a scene with nothing left unspecified.
struct LawRules {
  TangentialLimitRule tangential_limit = TangentialLimitRule::kTotal;
  ContactArmRule contact_arm = ContactArmRule::kReduced;
  WallSideRule wall_contact = WallSideRule::kOneSided;
  BondedContactRule bonded_contact = BondedContactRule::kAfterYield;
  // A contact with ξ/r_min above this is counted as outside Hertz's small-strain regime.
  double overlap_warning_ratio = kDefaultOverlapWarningRatio;
};

}  // namespace bpmcal
