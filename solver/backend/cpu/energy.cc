// CpuSystem::Energies: the kinetic and recoverable elastic energy of the current state, for the
// quasi-static checks (docs/validation.md). Kept out of system.cc: nothing on the step path.
//
// The formulas: solver/model/energy.h (shared with the CUDA backend).
#include <cmath>

#include "solver/backend/cpu/system.h"
#include "solver/model/energy.h"

namespace bpmcal {

SystemEnergies CpuSystem::Energies() const {
  SystemEnergies e;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    e.kinetic += 0.5 * mass_[i] * Norm2(v_[i]);
    if (inv_inertia_[i] > 0.0) e.kinetic += 0.5 * Norm2(w_[i]) / inv_inertia_[i];
  }
  auto hertz = ContactElasticEnergy;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if ((pair_active_[k] & 1) == 0) continue;  // bit 0: touched at the last load evaluation
    const Pair& pr = pairs_[k];
    const double rs = radius_[pr.i] + radius_[pr.j];
    const double xi = rs - Norm(x_[pr.i] - x_[pr.j]);
    if (!(xi > 0.0)) continue;
    const double r_eff = radius_[pr.i] * radius_[pr.j] / rs;
    e.contact += hertz(pp_params_[material_[pr.i] * n_materials_ + material_[pr.j]], r_eff, xi,
                       Vec3{pair_sx_[k], pair_sy_[k], pair_sz_[k]});
  }
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    const WallPair& wp = wall_pairs_[k];
    Vec3 normal;
    const double xi = WallOverlap(wp.wall, wp.i, &normal);
    if (!(xi > 0.0)) continue;
    e.contact += hertz(pw_params_[wp.wall * n_materials_ + material_[wp.i]], radius_[wp.i], xi,
                       wall_spring_[k]);
  }
  for (std::size_t b = 0; b < bond_i_.size(); ++b) {
    BondShape sh;
    sh.l0 = bond_.l0[b];
    sh.inv_l0 = bond_.inv_l0[b];
    sh.ea = bond_.ea[b];
    sh.k_t = bond_.k_t[b];
    sh.k_tw = bond_.k_tw[b];
    sh.k_be = bond_.k_be[b];
    BondHistory h;
    h.shear = {bond_.shear_x[b], bond_.shear_y[b], bond_.shear_z[b]};
    h.twist = bond_.twist[b];
    h.bend = {bond_.bend_x[b], bond_.bend_y[b], bond_.bend_z[b]};
    h.state = bond_.state[b];
    AddBondElasticEnergy(bond_params_, sh, h, bond_stress_[b], &e.bond);
  }
  return e;
}

}  // namespace bpmcal
