// CpuSystem::Energies: the kinetic and recoverable elastic energy of the current state, for the
// quasi-static checks (docs/validation.md). Kept out of system.cc: nothing on the step path.
//
// Contact (Hertz, physics.md §2.1): F_el = (4/3) E* sqrt(r*) xi^1.5 integrates to
//   U_n = (8/15) E* sqrt(r*) xi^2.5 = (2/5) F_el xi;
// the tangential spring holds U_t = k_t |xi_t|^2 / 2 with k_t = 8 G* sqrt(r* xi) at the current
// overlap (the incremental Mindlin spring's stored energy at the current stiffness).
// Bond (physics.md §2.2): the normal force F = sigma A relaxes along the unloading line of slope
// s E_b A / L0 (s = 1 intact, alpha_b quasi-broken in compression, alpha_bt in tension), so the
// recoverable energy is F^2 / (2 s E_b A / L0); shear k_t |xi_b|^2 / 2, twist M_tw^2 / (2 k_tw),
// bending |M_be|^2 / (2 k_be). Energy dissipated by plastic flow or friction is not counted.
#include <cmath>

#include "solver/backend/cpu/system.h"

namespace bpmcal {

SystemEnergies CpuSystem::Energies() const {
  SystemEnergies e;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    e.kinetic += 0.5 * mass_[i] * Norm2(v_[i]);
    if (inv_inertia_[i] > 0.0) e.kinetic += 0.5 * Norm2(w_[i]) / inv_inertia_[i];
  }
  auto hertz = [](const ContactParams& p, double r_eff, double xi, Vec3 spring) {
    const double root = std::sqrt(r_eff * xi);
    const double normal = (8.0 / 15.0) * p.e_star * root * xi * xi;
    const double k_t = 8.0 * p.g_star * root;
    return normal + 0.5 * k_t * Norm2(spring);
  };
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if ((pair_active_[k] & 1) == 0) continue;  // bit 0: touched at the last load evaluation
    const Pair& pr = pairs_[k];
    const double rs = radius_[pr.i] + radius_[pr.j];
    const double xi = rs - Norm(x_[pr.i] - x_[pr.j]);
    if (!(xi > 0.0)) continue;
    const double r_eff = radius_[pr.i] * radius_[pr.j] / rs;
    e.contact += hertz(pp_params_[material_[pr.i] * n_materials_ + material_[pr.j]], r_eff, xi,
                       pair_spring_[k]);
  }
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    const WallPair& wp = wall_pairs_[k];
    Vec3 normal;
    const double xi = WallOverlap(wp.wall, wp.i, &normal);
    if (!(xi > 0.0)) continue;
    e.contact += hertz(pw_params_[wp.wall * n_materials_ + material_[wp.i]], radius_[wp.i], xi,
                       wall_spring_[k]);
  }
  const AerogelParams& law = bond_params_.law;
  for (std::size_t b = 0; b < bond_i_.size(); ++b) {
    const double state = bond_.state[b];
    if (state == static_cast<double>(kBondRemoved)) continue;
    double slope = 1.0;
    if (!law.elastic_only && state == static_cast<double>(kBondQuasiBrokenCompression))
      slope = law.interlocking_ratio;
    if (!law.elastic_only && state == static_cast<double>(kBondQuasiBrokenTension))
      slope = law.tension_interlocking_ratio;
    const double k_n = slope * bond_.ea[b] * bond_.inv_l0[b];
    const double force = bond_stress_[b] * bond_.ea[b] / bond_params_.youngs_modulus;
    if (k_n > 0.0) e.bond += 0.5 * force * force / k_n;
    const double shear2 = bond_.shear_x[b] * bond_.shear_x[b] +
                          bond_.shear_y[b] * bond_.shear_y[b] + bond_.shear_z[b] * bond_.shear_z[b];
    const double bend2 = bond_.bend_x[b] * bond_.bend_x[b] + bond_.bend_y[b] * bond_.bend_y[b] +
                         bond_.bend_z[b] * bond_.bend_z[b];
    e.bond += 0.5 * bond_.k_t[b] * shear2;
    if (bond_.k_tw[b] > 0.0) e.bond += 0.5 * bond_.twist[b] * bond_.twist[b] / bond_.k_tw[b];
    if (bond_.k_be[b] > 0.0) e.bond += 0.5 * bend2 / bond_.k_be[b];
  }
  return e;
}

}  // namespace bpmcal
