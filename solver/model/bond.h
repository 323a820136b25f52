// Elastic beam bond with objective history rotation and the Dosta aerogel normal law
// (physics.md §2.2). Written once for the CPU and CUDA backends (no std::, no allocation).
#pragma once

#include <cmath>

#include "solver/model/aerogel_law.h"
#include "solver/model/hd.h"
#include "solver/model/real.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Constants shared by all bonds of a scene.
struct BondParams {
  double youngs_modulus = 0.0;  // E_b [Pa]
  double shear_modulus = 0.0;   // G_b = E_b / (2 (1 + ν_b)) [Pa]
  double viscous_ratio = 0.0;   // ζ, fraction of critical damping of the pair [-]; 0 = off
  AerogelParams law;
};

// Per-bond constants, set once at creation by MakeBondShape (stiffnesses precomputed so the
// per-step kernel does no divisions by L0). T = double, or a SIMD pack in the CPU backend.
template <class T>
struct BondShapeT {
  T l0 = T(0.0);      // L0 [m], initial centre distance
  T inv_l0 = T(0.0);  // 1/L0 [1/m]
  T ea = T(0.0);      // E_b A [N], A = π r_b²
  T k_t = T(0.0);     // G_b A/L0 [N/m]
  T k_tw = T(0.0);    // G_b J_b/L0 [N m/rad], J_b = 2 I_b
  T k_be = T(0.0);    // E_b I_b/L0 [N m/rad], I_b = π r_b⁴/4
  T c_n = T(0.0);     // ζ 2 sqrt(E_b A/L0 m*) [N s/m] (0 unless viscous damping is on)
  T c_t = T(0.0);     // ζ 2 sqrt(k_t m*) [N s/m]
};
using BondShape = BondShapeT<double>;

// Host/device: the constants of a bond of radius r_b [m] and initial length l0 [m] between
// particles of reduced mass m_eff [kg]. r_b, l0 > 0.
BPMCAL_HD BPMCAL_INLINE BondShape MakeBondShape(const BondParams& p, double r_b, double l0,
                                                double m_eff) {
  BondShape s{};
  const double area = M_PI * r_b * r_b;
  const double inertia = 0.25 * M_PI * r_b * r_b * r_b * r_b;
  s.l0 = l0;
  s.inv_l0 = 1.0 / l0;
  s.ea = p.youngs_modulus * area;
  s.k_t = p.shear_modulus * area / l0;
  s.k_tw = p.shear_modulus * 2.0 * inertia / l0;
  s.k_be = p.youngs_modulus * inertia / l0;
  if (p.viscous_ratio > 0.0) {
    s.c_n = p.viscous_ratio * 2.0 * sqrt(s.ea / l0 * m_eff);
    s.c_t = p.viscous_ratio * 2.0 * sqrt(s.k_t * m_eff);
  }
  return s;
}

// Per-bond history, rotated with the bond every step.
template <class T>
struct BondHistoryT {
  V3<T> shear{};       // ξ_b [m], ⊥ n
  T twist = T(0.0);    // M_tw = twist · n [N m] (kept as a scalar: M_tw stays along n exactly)
  V3<T> bend{};        // M_be [N m], ⊥ n
  V3<T> axis{};        // n_prev, unit; set to (x_i − x_j)/|x_i − x_j| at creation
  T state = T(0.0);    // aerogel-law state s: a kBond* enum value held as a number
  T plastic = T(0.0);  // ε_p [-]
};
using BondHistory = BondHistoryT<double>;

template <class T>
struct BondLoadsT {
  V3<T> force_i{};           // on i [N]; on j: −force_i
  V3<T> moment_i{};          // [N m]
  V3<T> moment_j{};          // [N m]
  T normal_stress = T(0.0);  // σ = E_b f(ε) = |F_nb|/A signed, tension + [Pa]
  T strain = T(0.0);         // ε [-]
};
using BondLoads = BondLoadsT<double>;

// Rotates v by the rotation taking unit vector a onto unit vector b (axis a × b, exact angle),
// without trigonometry: with k = a × b (|k| = sin θ) and c = a·b = cos θ, Rodrigues' formula is
//   v' = c v + k × v + (k·v) k / (1 + c).
// Exact (orthogonal up to rounding) for any θ < π; for c ≤ −1 + 1e-12 (a flip, impossible
// within one time step) v is returned unchanged. T = double or a SIMD pack (BeamBondT runs
// this very function).
template <class T>
BPMCAL_HD BPMCAL_INLINE V3<T> RotateOntoT(V3<T> a, V3<T> b, V3<T> v) {
  const V3<T> k = Cross(a, b);
  const T c = Dot(a, b);
  const auto turn = c > -1.0 + 1e-12;
  const T q = 1.0 / (1.0 + c);  // unused (Select) where c ≤ −1 + 1e-12
  return Select(turn, c * v + Cross(k, v) + (Dot(k, v) * q) * k, v);
}
BPMCAL_HD BPMCAL_INLINE Vec3 RotateOnto(Vec3 a, Vec3 b, Vec3 v) {
  return RotateOntoT<double>(a, b, v);
}

// Rotates v about unit axis n by the angle 2 atan(φ/2) = φ − φ³/12 + …, using the Cayley
// (rational) parametrisation t = tan(θ/2) = φ/2: cos θ = (1 − t²)/(1 + t²),
// sin θ = 2t/(1 + t²). The map is exactly orthogonal (so magnitudes are preserved, which is
// what objectivity needs) and avoids sin/cos; the angle error φ³/12 is ~1e-19 rad per step for
// the spins of a compaction (φ ~ 1e-6). T = double or a SIMD pack.
template <class T>
BPMCAL_HD BPMCAL_INLINE V3<T> RotateAboutT(V3<T> n, T phi, V3<T> v) {
  const T t = 0.5 * phi;
  const T inv = 1.0 / (1.0 + t * t);
  const T c = (1.0 - t * t) * inv;
  const T s = 2.0 * t * inv;
  return c * v + s * Cross(n, v) + ((1.0 - c) * Dot(n, v)) * n;
}
BPMCAL_HD BPMCAL_INLINE Vec3 RotateAbout(Vec3 n, double phi, Vec3 v) {
  return RotateAboutT<double>(n, phi, v);
}

// One bond step between particles i and j: positions x [m], velocities v [m/s], spins w
// [rad/s]; dt = Δt [s] ≥ 0 (dt = 0 evaluates the loads without a history increment, as at
// t = 0). Advances *h (never null). A removed bond returns zero loads.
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
//
// Rigid rotation (physics.md §2.2). The history rotation itself is exact (RotateOntoT) up to the
// Cayley twist angle (error φ³/12). The shear increment mixes the chord of the step,
// (v_i − v_j) Δt, whose tangential part is |d| sin φ for a rotation by φ per step, with the arc
// ω̄ × d Δt of length |d| φ: in rigid rotation ξ_b gains |d| (φ − sin φ) ≈ |d| φ³/6 per step,
// a bounded error (the spins adjust by δω/ω ≈ φ²/6 and the shear spring stops growing); with
// φ ~ 1e-6 in a compaction it is ~1e-22 m per step. docs/validation.md states the bound and
// tests/physics/rigid_rotation_test.cc measures it over many turns.
template <class T>
BPMCAL_HD BPMCAL_INLINE BondLoadsT<T> BeamBondT(const BondParams& p, const BondShapeT<T>& s,
                                                V3<T> x_i, V3<T> x_j, V3<T> v_i, V3<T> v_j,
                                                V3<T> w_i, V3<T> w_j, double dt,
                                                BondHistoryT<T>* h) {
  const V3<T> d = x_i - x_j;
  const T len2 = Norm2(d);
  const T inv_len = 1.0 / Sqrt(len2);
  const T len = len2 * inv_len;
  const V3<T> n = inv_len * d;
  const V3<T> w_mean = 0.5 * (w_i + w_j);

  // Objective rotation of the history with the bond: swing n_prev -> n, then the twist about
  // n by the mean spin, then the projection onto the plane ⊥ n (removes rounding drift).
  const T twist_angle = Dot(w_mean, n) * dt;
  V3<T> shear = RotateAboutT<T>(n, twist_angle, RotateOntoT<T>(h->axis, n, h->shear));
  V3<T> bend = RotateAboutT<T>(n, twist_angle, RotateOntoT<T>(h->axis, n, h->bend));
  shear -= Dot(shear, n) * n;
  bend -= Dot(bend, n) * n;
  h->axis = n;

  const V3<T> v_b = (v_i - v_j) - Cross(w_mean, d);
  const T v_bn = Dot(v_b, n);
  const V3<T> v_bt = v_b - v_bn * n;
  const V3<T> dw = w_i - w_j;
  const T dw_n = Dot(dw, n);
  const V3<T> dw_be = dw - dw_n * n;

  shear += dt * v_bt;
  h->twist = h->twist - s.k_tw * dw_n * dt;
  bend -= (s.k_be * dt) * dw_be;
  h->shear = shear;
  h->bend = bend;

  const T eps = (len - s.l0) * s.inv_l0;
  const T f = AerogelLaw(p.law, eps, &h->state, &h->plastic);
  const T f_normal = -s.ea * f - s.c_n * v_bn;  // along n, on i
  const V3<T> f_t = -s.k_t * shear - s.c_t * v_bt;
  const V3<T> m_bond = h->twist * n + bend;
  const V3<T> arm_moment = Cross(-0.5 * d, f_t);  // (−d/2) × F_t, the same on i and on j
  // A removed bond carries nothing (its history is no longer used).
  const auto gone = h->state == static_cast<double>(kBondRemoved);
  const V3<T> none{T(0.0), T(0.0), T(0.0)};
  BondLoadsT<T> out;
  out.force_i = Select(gone, none, f_normal * n + f_t);
  out.moment_i = Select(gone, none, m_bond + arm_moment);
  out.moment_j = Select(gone, none, arm_moment - m_bond);
  out.normal_stress = Select(gone, T(0.0), p.youngs_modulus * f);
  out.strain = Select(gone, T(0.0), eps);
  return out;
}

// Scalar form (CUDA and tests): the same function at T = double.
BPMCAL_HD BPMCAL_INLINE BondLoads BeamBond(const BondParams& p, const BondShape& s, Vec3 x_i,
                                           Vec3 x_j, Vec3 v_i, Vec3 v_j, Vec3 w_i, Vec3 w_j,
                                           double dt, BondHistory* h) {
  return BeamBondT<double>(p, s, x_i, x_j, v_i, v_j, w_i, w_j, dt, h);
}

}  // namespace bpmcal
