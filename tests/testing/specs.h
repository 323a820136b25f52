// Small specs several test folders share. Header-only over the generated protos.
#pragma once

#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal::test_util {

// One particle (r = 1 mm, E = 1 GPa, ν = 0.3, ρ = 1000 kg/m³, C_r = 0.5) in a dynamic run of
// 1 µs. Its Rayleigh time π r sqrt(ρ/G) / (0.1631 ν + 0.8766) with G = E / 2.6 is 5.5e-6 s, so
// Δt = 1e-7 s is stable: the spec passes bpmcal::ValidateSpec.
inline v1::SimulationSpec OneParticleSpec() {
  v1::SimulationSpec spec;
  auto* m = spec.mutable_scene()->add_materials();
  m->set_youngs_modulus_pa(1e9);
  m->set_poisson_ratio(0.3);
  m->set_density_kg_m3(1000);
  spec.mutable_scene()->mutable_particle_contact()->set_restitution(0.5);
  spec.mutable_scene()->add_particles()->set_radius_m(1e-3);
  spec.mutable_scenario()->set_time_step_s(1e-7);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-6);
  return spec;
}

}  // namespace bpmcal::test_util
