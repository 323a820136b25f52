// Small scene builders for the scenario tests (SI units).
#pragma once

#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal::scenario_testing {

inline void SetVec(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

// One soft material (E 10 MPa, ν 0.25, ρ 1000) and a steel one; contact laws set.
inline v1::Scene BaseScene() {
  v1::Scene s;
  v1::Material* m = s.add_materials();
  m->set_youngs_modulus_pa(1e7);
  m->set_poisson_ratio(0.25);
  m->set_density_kg_m3(1000.0);
  v1::Material* steel = s.add_materials();
  steel->set_youngs_modulus_pa(2.1e11);
  steel->set_poisson_ratio(0.3);
  steel->set_density_kg_m3(7850.0);
  for (v1::ContactLaw* c : {s.mutable_particle_contact(), s.mutable_wall_contact()}) {
    c->set_restitution(0.5);
    c->set_sliding_friction(0.3);
    c->set_rolling_friction(0.0);
  }
  v1::BondLaw* b = s.mutable_bond_law();
  b->set_youngs_modulus_pa(4e6);
  b->set_poisson_ratio(0.2);
  b->set_yield_strain(0.0352);
  b->set_softening_ratio(-0.9);
  b->set_interlocking_ratio(30.0);
  return s;
}

inline v1::Particle* AddParticle(v1::Scene* s, double x, double y, double z, double r) {
  v1::Particle* p = s->add_particles();
  SetVec(p->mutable_position_m(), x, y, z);
  p->set_radius_m(r);
  return p;
}

}  // namespace bpmcal::scenario_testing
