// Elastic beam bond with objective history rotation and the Dosta aerogel normal law
// (physics.md §2.2). Written once for the CPU and CUDA backends (no std::, no allocation).
#pragma once

#include <cmath>

#include "solver/model/aerogel_law.h"
#include "solver/model/hd.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Constants shared by all bonds of a scene.
struct BondParams {
  double youngs_modulus = 0.0;  // E_b [Pa]
  double shear_modulus = 0.0;   // G_b = E_b / (2 (1 + ν_b)) [Pa]
  double viscous_ratio = 0.0;   // ζ, fraction of critical damping of the pair [-]; 0 = off
  AerogelParams law;
};

// Per-bond constants, set once at creation.
struct BondShape {
  double l0 = 0.0;       // L0 [m], initial centre distance
  double area = 0.0;     // A = π r_b² [m²]
  double inertia = 0.0;  // I_b = π r_b⁴ / 4 [m⁴]; J_b = 2 I_b
  double m_eff = 0.0;    // m* = m_i m_j / (m_i + m_j) [kg] (viscous damping only)
};

// Per-bond history, rotated with the bond every step.
struct BondHistory {
  Vec3 shear;           // ξ_b [m], ⊥ n
  double twist = 0.0;   // M_tw = twist · n [N m] (kept as a scalar: M_tw stays along n exactly)
  Vec3 bend;            // M_be [N m], ⊥ n
  Vec3 axis;            // n_prev, unit; set to (x_i − x_j)/|x_i − x_j| at creation
  AerogelState law;
};

struct BondLoads {
  Vec3 force_i;               // on i [N]; on j: −force_i
  Vec3 moment_i;              // [N m]
  Vec3 moment_j;              // [N m]
  double normal_stress = 0.0;  // σ = E_b f(ε) = |F_nb|/A signed, tension + [Pa]
  double strain = 0.0;         // ε [-]
};

// Rotates v by the rotation taking unit vector a onto unit vector b (axis a × b, exact angle),
// without trigonometry: with k = a × b (|k| = sin θ) and c = a·b = cos θ, Rodrigues' formula is
//   v' = c v + k × v + (k·v) k / (1 + c).
// Exact (orthogonal up to rounding) for any θ < π; for c ≤ −1 + 1e-12 (a flip, impossible
// within one time step) v is returned unchanged.
BPMCAL_HD BPMCAL_INLINE Vec3 RotateOnto(Vec3 a, Vec3 b, Vec3 v) {
  const Vec3 k = Cross(a, b);
  const double c = Dot(a, b);
  if (c <= -1.0 + 1e-12) return v;
  return c * v + Cross(k, v) + (Dot(k, v) / (1.0 + c)) * k;
}

// Rotates v about unit axis n by the angle 2 atan(φ/2) = φ − φ³/12 + …, using the Cayley
// (rational) parametrisation t = tan(θ/2) = φ/2: cos θ = (1 − t²)/(1 + t²),
// sin θ = 2t/(1 + t²). The map is exactly orthogonal (so magnitudes are preserved, which is
// what objectivity needs) and avoids sin/cos; the angle error φ³/12 is ~1e-19 rad per step for
// the spins of a compaction (φ ~ 1e-6).
BPMCAL_HD BPMCAL_INLINE Vec3 RotateAbout(Vec3 n, double phi, Vec3 v) {
  const double t = 0.5 * phi;
  const double inv = 1.0 / (1.0 + t * t);
  const double c = (1.0 - t * t) * inv;
  const double s = 2.0 * t * inv;
  return c * v + s * Cross(n, v) + ((1.0 - c) * Dot(n, v)) * n;
}

// One bond step between particles i and j: positions x [m], velocities v [m/s], spins w
// [rad/s]; dt = Δt [s]. Advances *h (never null). A removed bond returns zero loads.
//
//   d = x_i − x_j, L = |d|, n = d/L, ε = (L − L0)/L0
//   history rotation: R = R_twist(n, ω̄·n Δt) ∘ R_swing(n_prev → n), ω̄ = (ω_i + ω_j)/2,
//     applied to ξ_b and M_be; then ξ_b, M_be are projected onto the plane ⊥ n (removes
//     rounding drift). M_tw = τ n follows n exactly.
//   v_b = (v_i − v_j) − ω̄ × d,  v_bt = v_b − (v_b·n) n,  Δω = ω_i − ω_j
//   ξ_b += v_bt Δt;          F_t = −(G_b A/L0) ξ_b
//   τ   += −(G_b J_b/L0) (Δω·n) Δt
//   M_be += −(E_b I_b/L0) (Δω − (Δω·n) n) Δt
//   F_nb = −E_b A f(ε) n     (f from AerogelNormalLaw; tension f > 0 pulls i toward j)
//   optional viscous part (ζ > 0): −ζ 2 sqrt(k_nb m*) (v_b·n) n − ζ 2 sqrt(k_tb m*) v_bt
//   on i: F = F_nb + F_t,  M_i = M_tw + M_be + (−d/2) × F_t
//   on j: −F,              M_j = −(M_tw + M_be) + (d/2) × (−F_t)
// Σ forces = 0 and Σ moments about any point = d × F_nb = 0 (F_nb ∥ d) by construction.
BPMCAL_HD BPMCAL_INLINE BondLoads BeamBond(const BondParams& p, const BondShape& s, Vec3 x_i,
                                           Vec3 x_j, Vec3 v_i, Vec3 v_j, Vec3 w_i, Vec3 w_j,
                                           double dt, BondHistory* h) {
  BondLoads out;
  if (h->law.state == kBondRemoved) return out;
  const Vec3 d = x_i - x_j;
  const double len = Norm(d);
  const Vec3 n = (1.0 / len) * d;
  const Vec3 w_mean = 0.5 * (w_i + w_j);

  // Objective rotation of the history with the bond.
  Vec3 shear = RotateOnto(h->axis, n, h->shear);
  Vec3 bend = RotateOnto(h->axis, n, h->bend);
  const double phi = Dot(w_mean, n) * dt;
  shear = RotateAbout(n, phi, shear);
  bend = RotateAbout(n, phi, bend);
  shear -= Dot(shear, n) * n;
  bend -= Dot(bend, n) * n;
  h->axis = n;

  const Vec3 v_b = (v_i - v_j) - Cross(w_mean, d);
  const double v_bn = Dot(v_b, n);
  const Vec3 v_bt = v_b - v_bn * n;
  const Vec3 dw = w_i - w_j;
  const double dw_n = Dot(dw, n);
  const Vec3 dw_be = dw - dw_n * n;

  const double inv_l0 = 1.0 / s.l0;
  const double k_t = p.shear_modulus * s.area * inv_l0;
  shear += dt * v_bt;
  h->twist -= p.shear_modulus * (2.0 * s.inertia) * inv_l0 * dw_n * dt;
  bend -= (p.youngs_modulus * s.inertia * inv_l0 * dt) * dw_be;
  h->shear = shear;
  h->bend = bend;

  const double eps = (len - s.l0) * inv_l0;
  const double f = AerogelNormalLaw(p.law, eps, &h->law);
  if (h->law.state == kBondRemoved) return out;
  double f_normal = -p.youngs_modulus * s.area * f;  // along n, on i
  Vec3 f_t = -k_t * shear;
  if (p.viscous_ratio > 0.0) {
    const double k_n = p.youngs_modulus * s.area * inv_l0;
    f_normal -= p.viscous_ratio * 2.0 * sqrt(k_n * s.m_eff) * v_bn;
    f_t -= (p.viscous_ratio * 2.0 * sqrt(k_t * s.m_eff)) * v_bt;
  }
  const Vec3 m_bond = h->twist * n + bend;
  const Vec3 arm_moment = Cross(-0.5 * d, f_t);  // (−d/2) × F_t, the same on i and on j
  out.force_i = f_normal * n + f_t;
  out.moment_i = m_bond + arm_moment;
  out.moment_j = arm_moment - m_bond;
  out.normal_stress = p.youngs_modulus * f;
  out.strain = eps;
  return out;
}

}  // namespace bpmcal
