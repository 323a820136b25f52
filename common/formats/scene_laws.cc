#include "common/formats/scene_laws.h"

namespace bpmcal {

LawRules ResolveLawRules(const v1::Scene& scene) {
  const bool musen = scene.compatibility() == v1::COMPATIBILITY_MUSEN;
  LawRules r;
  switch (scene.tangential_limit()) {
    case v1::TANGENTIAL_LIMIT_TOTAL:
      r.tangential_limit = TangentialLimitRule::kTotal;
      break;
    case v1::TANGENTIAL_LIMIT_SPRING_ONLY:
      r.tangential_limit = TangentialLimitRule::kSpringOnly;
      break;
    default:
      r.tangential_limit = musen ? TangentialLimitRule::kSpringOnly : TangentialLimitRule::kTotal;
  }
  switch (scene.contact_arm()) {
    case v1::CONTACT_ARM_REDUCED:
      r.contact_arm = ContactArmRule::kReduced;
      break;
    case v1::CONTACT_ARM_RADIUS:
      r.contact_arm = ContactArmRule::kRadius;
      break;
    default:
      r.contact_arm = musen ? ContactArmRule::kRadius : ContactArmRule::kReduced;
  }
  switch (scene.wall_contact_rule()) {
    case v1::WALL_CONTACT_RULE_ONE_SIDED:
      r.wall_contact = WallSideRule::kOneSided;
      break;
    case v1::WALL_CONTACT_RULE_TWO_SIDED:
      r.wall_contact = WallSideRule::kTwoSided;
      break;
    default:
      r.wall_contact = musen ? WallSideRule::kTwoSided : WallSideRule::kOneSided;
  }
  switch (scene.bonded_contact()) {
    case v1::BONDED_CONTACT_AFTER_YIELD:
      r.bonded_contact = BondedContactRule::kAfterYield;
      break;
    case v1::BONDED_CONTACT_NEVER:
      r.bonded_contact = BondedContactRule::kNever;
      break;
    case v1::BONDED_CONTACT_ALWAYS:
      r.bonded_contact = BondedContactRule::kAlways;
      break;
    default:
      r.bonded_contact = musen ? BondedContactRule::kAlways : BondedContactRule::kAfterYield;
  }
  r.overlap_warning_ratio = scene.overlap_warning_ratio() > 0.0 ? scene.overlap_warning_ratio()
                                                                : kDefaultOverlapWarningRatio;
  return r;
}

BondParams MakeBondParams(const v1::BondLaw& bl) {
  const AerogelParams defaults;
  BondParams bp;
  bp.youngs_modulus = bl.youngs_modulus_pa();
  bp.shear_modulus = bl.youngs_modulus_pa() / (2.0 * (1.0 + bl.poisson_ratio()));
  bp.viscous_ratio = bl.viscous_ratio();
  bp.law.yield_strain = bl.yield_strain();
  bp.law.softening_ratio = bl.softening_ratio();
  bp.law.interlocking_ratio = bl.interlocking_ratio();
  bp.law.tension_yield_strain =
      bl.has_tension_yield_strain() ? bl.tension_yield_strain() : defaults.tension_yield_strain;
  bp.law.tension_softening_ratio = bl.has_tension_softening_ratio()
                                       ? bl.tension_softening_ratio()
                                       : defaults.tension_softening_ratio;
  bp.law.tension_interlocking_ratio = bl.has_tension_interlocking_ratio()
                                          ? bl.tension_interlocking_ratio()
                                          : defaults.tension_interlocking_ratio;
  bp.law.break_strain = bl.has_break_strain() ? bl.break_strain() : defaults.break_strain;
  bp.law.elastic_only = bl.elastic_only();
  return bp;
}

ContactParams MakePairContactParams(const v1::Material& a, const v1::Material& b,
                                    const v1::ContactLaw& law, const LawRules& rules) {
  return MakeContactParams(a.youngs_modulus_pa(), a.poisson_ratio(), b.youngs_modulus_pa(),
                           b.poisson_ratio(), law.restitution(), law.sliding_friction(),
                           law.rolling_friction(), rules.tangential_limit, rules.contact_arm);
}

}  // namespace bpmcal
