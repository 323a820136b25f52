// The laws' plain parameters resolved from a scene, ONCE, for every backend: the law switches
// of physics.md §2.1, §2.4, §2.5 (compatibility = musen and the explicit rules), the bond law
// with its tension-side defaults, and the contact constants of a material pair. The model
// functions (solver/model/) take only these plain values, never the proto.
//
// Thread safety: pure functions. Units: SI, as scene.proto.
#pragma once

#include <cstdint>

#include "bpmcal/v1/scene.pb.h"
#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/law_rules.h"

namespace bpmcal {

// WallSideRule, BondedContactRule, LawRules and kDefaultOverlapWarningRatio live in
// solver/model/law_rules.h (plain values the backends take).

// Resolves the switches: an explicitly set rule wins; an UNSPECIFIED one takes the value that
// `compatibility` implies (MUSEN: bonded_contact ALWAYS, tangential_limit SPRING_ONLY,
// wall_contact_rule TWO_SIDED, contact_arm RADIUS; otherwise bpmcal's defaults AFTER_YIELD,
// TOTAL, ONE_SIDED, REDUCED). overlap_warning_ratio ≤ 0 (unset) gives 0.5. Never fails:
// values outside the enums are rejected earlier by ValidateSpec.
LawRules ResolveLawRules(const v1::Scene& scene);

// The bond law's constants: G_b = E_b/(2(1+ν_b)); unset tension-side fields take the defaults
// written once in AerogelParams (ε_yt 0.05, β_t 0, α_bt 0.1, ε_bt 0.5).
BondParams MakeBondParams(const v1::BondLaw& law);

// Contact constants of material a against material b (b = the wall's material for a wall
// contact) under `law` and the resolved rules.
ContactParams MakePairContactParams(const v1::Material& a, const v1::Material& b,
                                    const v1::ContactLaw& law, const LawRules& rules);

}  // namespace bpmcal
