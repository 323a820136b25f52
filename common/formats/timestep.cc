// Time-step estimate (physics.md §2.3).
//
//   Rayleigh time  T_R = π r sqrt(ρ/G) / (0.1631 ν + 0.8766)   (Li et al. 2005; G = E/(2(1+ν)))
//   oscillator     T_k = 2 sqrt(m/k)   (leapfrog on m ẍ = −k x is stable iff ω Δt < 2)
//   Δt_limit = min(T_R over particles, T_k over the stiffest bond and contact modes)
//   RecommendedTimeStep = kTimeStepSafety × Δt_limit
// Bond modes use m = the lighter particle (k against a fixed partner: the conservative
// single-spring bound of physics.md), with k ∈ {k_nb, α_b k_nb, α_bt k_nb, k_tb}; rotational
// modes compare E_b I_b/L0, G_b J_b/L0 and the shear-arm coupling k_tb (L0/2)² with I = 0.4 m r².
// Contacts use the Hertz k_n = 2E* sqrt(ξ r*) and k_t = 8G* sqrt(ξ r*) at ξ = 0.05 r* with m*.
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "common/formats/agglomerate_params.h"
#include "common/formats/scene_laws.h"
#include "common/formats/system_resolve.h"
#include "common/formats/validate.h"
#include "solver/model/bond.h"
#include "solver/model/contact.h"

namespace bpmcal {
namespace internal {

double StabilityLimit(const SystemSpec& s) {
  double limit = std::numeric_limits<double>::infinity();
  auto osc = [&](double m, double k) {
    if (k > 0.0 && m > 0.0) limit = std::min(limit, 2.0 * std::sqrt(m / k));
  };
  // Particles: Rayleigh time and the stiffest contact with a like particle and with each wall.
  // Stiffnesses come from the contact law's own functions (solver/model/contact.h) on the
  // resolved constants; the law switches do not change them.
  const ParticleArrays& pa = s.particles;
  const std::size_t nm = s.material_count();
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const std::uint32_t a = pa.material[i];
    const MaterialProps& mat = s.materials[a];
    const double r = pa.radius[i], nu = mat.poisson_ratio, e = mat.youngs_modulus_pa;
    const double g = e / (2.0 * (1.0 + nu));
    limit = std::min(limit, M_PI * r * std::sqrt(mat.density_kg_m3 / g) / (0.1631 * nu + 0.8766));
    const double m = pa.mass[i];
    const double r_pp = 0.5 * r;
    const double xi_pp = kReferenceOverlap * r_pp;
    const ContactParams& pp = s.pp_params[a * nm + a];
    osc(0.5 * m, HertzNormalStiffness(pp, xi_pp, r_pp));
    osc(0.5 * m, HertzTangentialStiffness(pp, xi_pp, r_pp));
    for (std::size_t w = 0; w < s.walls.size(); ++w) {
      const ContactParams& pw = s.pw_params[w * nm + a];
      osc(m, HertzNormalStiffness(pw, kReferenceOverlap * r, r));
      osc(m, HertzTangentialStiffness(pw, kReferenceOverlap * r, r));
    }
  }
  // Bonds: the stiffnesses of their resolved shapes (MakeBondShape, solver/model/bond.h).
  const BondParams& bp = s.bond_params;
  const double alpha =
      bp.law.elastic_only
          ? 1.0
          : std::max({1.0, bp.law.interlocking_ratio, bp.law.tension_interlocking_ratio});
  for (std::size_t b = 0; b < s.bond_count(); ++b) {
    const std::uint32_t i = s.bonds.i[b], j = s.bonds.j[b];
    const double m = std::min(pa.mass[i], pa.mass[j]);
    const double r = std::min(pa.radius[i], pa.radius[j]);
    const double rot_i = 0.4 * m * r * r;
    const BondShape& sh = s.bonds.shape[b];
    osc(m, alpha * sh.ea * sh.inv_l0);
    osc(m, sh.k_t);
    osc(rot_i, sh.k_be);
    osc(rot_i, sh.k_tw);
    osc(rot_i, sh.k_t * 0.25 * sh.l0 * sh.l0);
  }
  return limit;
}

double StabilityLimit(const v1::Scene& s) {
  absl::StatusOr<SystemSpec> resolved = ResolveScene(s);
  return resolved.ok() ? StabilityLimit(*resolved) : 0.0;  // callers validate first; 0 refuses
}

double SpecStabilityLimit(const v1::SimulationSpec& spec) {
  const v1::Scene& scene = spec.scene();
  bool needs_plate = false;
  if (spec.scenario().has_compaction()) {
    bool piston = false, bottom = false;
    for (const v1::Wall& w : scene.walls()) {
      piston = piston || w.name() == "piston";
      bottom = bottom || w.name() == "bottom";
    }
    needs_plate = !(piston && bottom);  // RunSimulation adds them (run.cc)
  }
  if (!scene.has_agglomerate() && !needs_plate) return StabilityLimit(scene);
  // A probe scene: particle-free scenes (agglomerates) are copied cheaply; an explicit scene is
  // copied once, which is O(particles) like StabilityLimit itself.
  v1::Scene probe = scene;
  if (needs_plate) {
    v1::Wall* plate = probe.add_walls();
    plate->set_material(spec.scenario().compaction().piston_material());
    plate->mutable_plane()->mutable_normal()->set_z(1.0);
  }
  if (scene.has_agglomerate()) {
    absl::StatusOr<AgglomerateParams> a = ResolveAgglomerate(scene.agglomerate());
    if (!a.ok()) return 0.0;  // callers validate first; 0 refuses any Δt
    probe.clear_agglomerate();
    const double r = a->particle_radius_m;
    // The bond modes are not monotone in L0 (k_nb, bending and twisting fall with it, the
    // shear-arm coupling k_tb (L0/2)² grows), so both ends of the possible lengths are probed:
    // the shortest bond of a converged packing and the longest the gap range allows.
    const double l0_min = 2.0 * r + std::max(a->gap_min_m, -a->overlap_tolerance_m);
    const double l0_max = 2.0 * r + a->gap_max_m;
    for (int k = 0; k < 2; ++k) {
      v1::Particle* p = probe.add_particles();
      p->set_radius_m(r);
      p->set_material(0);
      p->mutable_position_m()->set_x(k * l0_min);
    }
    for (double l0 : {l0_min, l0_max}) {
      v1::Bond* b = probe.add_bonds();
      b->set_i(0);
      b->set_j(1);
      b->set_radius_m(a->bond_radius_m);
      b->set_initial_length_m(l0);
    }
  }
  return StabilityLimit(probe);
}

absl::Status CheckTimeStep(double dt, double limit, bool force) {
  if (dt <= kRefuseFactor * limit || force) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrFormat(
      "scenario.time_step_s: dt = %.6g s exceeds the stability limit %.6g s (refused above "
      "%.3g x the limit); recommended dt = %.6g s; set scenario.force_time_step to run anyway",
      dt, limit, kRefuseFactor, kTimeStepSafety * limit));
}

}  // namespace internal

double RecommendedTimeStep(const v1::Scene& prepared_scene) {
  return internal::kTimeStepSafety * internal::StabilityLimit(prepared_scene);
}

}  // namespace bpmcal
