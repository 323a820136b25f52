// Recoverable elastic energies of one contact and one bond, for the quasi-static checks
// (docs/validation.md), written once for every backend. Host/device (BPMCAL_HD), no std::.
//
// Contact (Hertz, physics.md §2.1): F_el = (4/3) E* sqrt(r*) ξ^1.5 integrates to
//   U_n = (8/15) E* sqrt(r*) ξ^2.5 = (2/5) F_el ξ;
// the tangential spring holds U_t = k_t |ξ_t|²/2 with k_t = 8 G* sqrt(r* ξ) at the current
// overlap (the incremental Mindlin spring's stored energy at the current stiffness).
// Bond (physics.md §2.2): the normal force F = σ A relaxes along the unloading line of slope
// s E_b A / L0 (s = 1 intact, α_b quasi-broken in compression, α_bt in tension), so the
// recoverable energy is F²/(2 s E_b A/L0); shear k_t |ξ_b|²/2, twist M_tw²/(2 k_tw), bending
// |M_be|²/(2 k_be). Energy dissipated by plastic flow or friction is not counted.
#pragma once

#include <cmath>

#include "solver/model/aerogel_law.h"
#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/hd.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// U_n + U_t of a contact with overlap ξ > 0 [m], effective radius r* [m] and tangential
// spring ξ_t [m] [J].
BPMCAL_HD BPMCAL_INLINE double ContactElasticEnergy(const ContactParams& p, double r_eff, double xi,
                                                    Vec3 spring) {
  const double root = sqrt(r_eff * xi);
  const double normal = (8.0 / 15.0) * p.e_star * root * xi * xi;
  const double k_t = 8.0 * p.g_star * root;
  return normal + 0.5 * k_t * Norm2(spring);
}

// Adds the recoverable energy of one bond (shape s, history h, normal stress σ [Pa]) to *acc
// [J], term by term in a fixed order (so every backend's sum has the same bits). A removed bond
// adds nothing.
BPMCAL_HD BPMCAL_INLINE void AddBondElasticEnergy(const BondParams& p, const BondShape& s,
                                                  const BondHistory& h, double stress,
                                                  double* acc) {
  const double state = h.state;
  if (state == static_cast<double>(kBondRemoved)) return;
  double slope = 1.0;
  if (!p.law.elastic_only && state == static_cast<double>(kBondQuasiBrokenCompression))
    slope = p.law.interlocking_ratio;
  if (!p.law.elastic_only && state == static_cast<double>(kBondQuasiBrokenTension))
    slope = p.law.tension_interlocking_ratio;
  const double k_n = slope * s.ea * s.inv_l0;
  const double force = stress * s.ea / p.youngs_modulus;
  if (k_n > 0.0) *acc += 0.5 * force * force / k_n;
  const double shear2 = h.shear.x * h.shear.x + h.shear.y * h.shear.y + h.shear.z * h.shear.z;
  const double bend2 = h.bend.x * h.bend.x + h.bend.y * h.bend.y + h.bend.z * h.bend.z;
  *acc += 0.5 * s.k_t * shear2;
  if (s.k_tw > 0.0) *acc += 0.5 * h.twist * h.twist / s.k_tw;
  if (s.k_be > 0.0) *acc += 0.5 * bend2 / s.k_be;
}

}  // namespace bpmcal
