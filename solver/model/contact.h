// Hertz–Mindlin contact with Tsuji damping, Coulomb sliding and constant-torque rolling
// resistance (physics.md §2.1). One function serves particle–particle and particle–wall
// contacts: a wall is a "particle j" with r_j = 0, ω_j = 0, the wall's velocity as v_j, and
// r* = r_i, m* = m_i. Written once for the CPU and CUDA backends (no std::, no allocation).
#pragma once

#include <cmath>
#include <cstdint>

#include "solver/model/contact_point.h"
#include "solver/model/hd.h"
#include "solver/model/real.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// How the Coulomb limit caps the tangential force (physics.md §2.1; values as
// v1::TangentialLimit minus one, resolved on the host by ResolveLawRules).
enum class TangentialLimitRule : std::uint8_t {
  kTotal = 0,       // |F_s + F_d| ≤ μ_s max(F_n·n, 0); spring reset to −(F_t − F_d)/k_t
  kSpringOnly = 1,  // MUSEN 1.74: |F_s| ≤ μ_s |F_n·n| tested; F_d added uncapped while sticking
};

// Lever arm of the tangential force in the contact moments (physics.md §2.1, §2.5).
enum class ContactArmRule : std::uint8_t {
  kReduced = 0,  // |a_i| = r_i − ξ_n/2 (the contact point)
  kRadius = 1,   // |a_i| = r_i in the moment (MUSEN 1.74); v_rel still uses the contact point
};

// Material-pair constants of one contact type, precomputed on the host (MakeContactParams).
// T = double (ContactParams: the host, CUDA), or a SIMD pack of the CPU backend holding one
// contact type per lane; the two rules are scene-wide, so a pack shares them.
template <class T>
struct ContactParamsT {
  T e_star = T(0.0);      // E* [Pa]: 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j
  T g_star = T(0.0);      // G* [Pa]: 1/G* = (2−ν_i)/G_i + (2−ν_j)/G_j, G = E/(2(1+ν))
  T alpha = T(0.0);       // α = ln C_r / sqrt(π² + ln² C_r) ≤ 0 [-]
  T sqrt_kt_kn = T(0.0);  // sqrt(k_t/k_n) = sqrt(4 G*/E*) [-]
  T mu_s = T(0.0);        // sliding friction μ_s [-]
  T mu_r = T(0.0);        // rolling friction μ_r [-] (times r_i: a length)
  TangentialLimitRule tangential_limit = TangentialLimitRule::kTotal;
  ContactArmRule arm = ContactArmRule::kReduced;
};
using ContactParams = ContactParamsT<double>;

// Geometry and kinematics of one touching pair. n is the unit normal from j to i (for a wall:
// the wall normal pointing at the particle); overlap ξ_n = r_i + r_j − |x_i − x_j| > 0 [m].
template <class T>
struct ContactKinematicsT {
  V3<T> n{};
  T overlap = T(0.0);  // ξ_n [m]
  T r_i = T(0.0);      // [m]
  T r_j = T(0.0);      // [m] (0 for a wall)
  T r_eff = T(0.0);    // r* [m]
  T m_eff = T(0.0);    // m* [kg]
  V3<T> v_i{}, w_i{};  // velocity [m/s], spin [rad/s] of i
  V3<T> v_j{}, w_j{};  // of j (wall: its translation velocity, zero spin)
};
using ContactKinematics = ContactKinematicsT<double>;

// Loads of one contact. On j: force −force_i and moment moment_j.
template <class T>
struct ContactLoadsT {
  V3<T> force_i{};            // [N]
  V3<T> moment_i{};           // [N m]
  V3<T> moment_j{};           // [N m]
  T normal_elastic = T(0.0);  // |F_n,el| = (2/3) k_n ξ_n [N]
};
using ContactLoads = ContactLoadsT<double>;

// 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j [Pa] (Johnson, Contact Mechanics, eq. 4.22). E > 0.
BPMCAL_HD BPMCAL_INLINE double EffectiveYoungsModulus(double e_i, double nu_i, double e_j,
                                                      double nu_j) {
  return 1.0 / ((1.0 - nu_i * nu_i) / e_i + (1.0 - nu_j * nu_j) / e_j);
}

// 1/G* = (2−ν_i)/G_i + (2−ν_j)/G_j with G = E/(2(1+ν)) [Pa] (Mindlin). E > 0.
BPMCAL_HD BPMCAL_INLINE double EffectiveShearModulus(double e_i, double nu_i, double e_j,
                                                     double nu_j) {
  const double g_i = e_i / (2.0 * (1.0 + nu_i));
  const double g_j = e_j / (2.0 * (1.0 + nu_j));
  return 1.0 / ((2.0 - nu_i) / g_i + (2.0 - nu_j) / g_j);
}

// Hertz–Mindlin stiffnesses at overlap ξ_n [m] and effective radius r* [m]:
// k_n = 2 E* sqrt(ξ_n r*), k_t = 8 G* sqrt(ξ_n r*) [N/m]. The contact law and the time-step
// estimate both call these. T = double or a SIMD pack (real.h).
template <class T>
BPMCAL_HD BPMCAL_INLINE T HertzNormalStiffnessT(const ContactParamsT<T>& p, T overlap, T r_eff) {
  return 2.0 * p.e_star * Sqrt(overlap * r_eff);
}
template <class T>
BPMCAL_HD BPMCAL_INLINE T HertzTangentialStiffnessT(const ContactParamsT<T>& p, T overlap,
                                                    T r_eff) {
  return 8.0 * p.g_star * Sqrt(overlap * r_eff);
}
BPMCAL_HD BPMCAL_INLINE double HertzNormalStiffness(const ContactParams& p, double overlap,
                                                    double r_eff) {
  return HertzNormalStiffnessT<double>(p, overlap, r_eff);
}
BPMCAL_HD BPMCAL_INLINE double HertzTangentialStiffness(const ContactParams& p, double overlap,
                                                        double r_eff) {
  return HertzTangentialStiffnessT<double>(p, overlap, r_eff);
}

// Builds the pair constants. Host side; inputs E > 0 [Pa], 0 ≤ ν < 0.5, 0 < C_r ≤ 1; the rules
// default to bpmcal's (total Coulomb limit, reduced arm).
inline ContactParams MakeContactParams(double e_i, double nu_i, double e_j, double nu_j,
                                       double restitution, double mu_s, double mu_r,
                                       TangentialLimitRule limit = TangentialLimitRule::kTotal,
                                       ContactArmRule arm = ContactArmRule::kReduced) {
  ContactParams p;
  p.e_star = EffectiveYoungsModulus(e_i, nu_i, e_j, nu_j);
  p.g_star = EffectiveShearModulus(e_i, nu_i, e_j, nu_j);
  p.tangential_limit = limit;
  p.arm = arm;
  const double ln_cr = std::log(restitution);
  p.alpha = ln_cr / std::sqrt(M_PI * M_PI + ln_cr * ln_cr);
  p.sqrt_kt_kn = std::sqrt(4.0 * p.g_star / p.e_star);
  p.mu_s = mu_s;
  p.mu_r = mu_r;
  return p;
}

// One contact step. `spring` (never null) is the pair's tangential spring ξ_t [m]: it is first
// rotated into the current tangent plane and rescaled to its old length, then ξ_t += v_t Δt.
// dt = Δt [s] ≥ 0 (dt = 0 evaluates the loads without adding a history increment).
//
//   k_n = 2 E* sqrt(ξ_n r*),  k_t = 8 G* sqrt(ξ_n r*)                              [N/m]
//   a_i = −(r_i − ξ_n/2) n,   a_j = +(r_j − ξ_n/2) n                                [m]
//   v_rel = (v_i + ω_i × a_i) − (v_j + ω_j × a_j),  v_n = v_rel·n,  v_t = v_rel − v_n n
//   F_n = [(2/3) k_n ξ_n + 2 sqrt(5/6) α sqrt(k_n m*) v_n] n
//   F_s = −k_t ξ_t,  F_d = 2 sqrt(5/6) α sqrt(k_t m*) v_t
//   total (default):  f_lim = μ_s max(F_n·n, 0); F_t = F_s + F_d;
//                     |F_t| > f_lim: F_t = f_lim F_t/|F_t|, ξ_t = −(F_t − F_d)/k_t (⊥ n),
//                     or ξ_t = 0 where (F_t − F_d)·F_t ≤ 0 (the dashpot alone is over the cap)
//   spring_only (MUSEN 1.74): |F_s| ≤ μ_s |F_n·n|: F_t = F_s + F_d;
//                     else F_t = μ_s |F_n·n| F_s/|F_s|, ξ_t = −F_t/k_t
//   τ_i = −μ_r r_i |F_n,el| ω_i/|ω_i|  (zero when ω_i = 0), same for j
//   moment arms: reduced: a_i, a_j as above; radius: b_i = −r_i n, b_j = +r_j n
//   on i: F_n + F_t, b_i × F_t + τ_i;   on j: −(F_n + F_t), b_j × (−F_t) + τ_j
//
// Choice (as MUSEN): F_n is NOT clipped at zero while the spheres overlap. With the Tsuji form
// the damping is then a linear function of v_n with the Hertz-scaled coefficient, so the
// restitution of a binary impact equals C_r for any impact speed; clipping would make it
// speed dependent. Near separation the pair may pull slightly (a tiny attractive tail); with
// the total rule friction vanishes there (f_lim = 0), so |F_t| ≤ μ_s max(F_n·n, 0) holds at
// every step, contact onset included (where the dashpot alone can exceed μ_s F_n).
//
// Written branch-free over T (double, or a SIMD pack of the CPU backend): every per-contact
// branch is a Select, so each lane of a pack performs exactly the scalar operations and gives
// the same bits; only the scene-wide rules (p.tangential_limit, p.arm) are real branches.
template <class T>
BPMCAL_HD BPMCAL_INLINE ContactLoadsT<T> HertzMindlinContactT(const ContactParamsT<T>& p,
                                                              const ContactKinematicsT<T>& c,
                                                              double dt, V3<T>* spring) {
  // 2 sqrt(5/6): Tsuji et al. (1992) in the form used by MUSEN / Thornton's review.
  const double kTsuji = 1.8257418583505538;  // 2 * sqrt(5/6)
  const T zero(0.0);
  const V3<T> none{zero, zero, zero};
  const V3<T> n = c.n;
  const T k_n = HertzNormalStiffnessT<T>(p, c.overlap, c.r_eff);
  const T k_t = HertzTangentialStiffnessT<T>(p, c.overlap, c.r_eff);
  const V3<T> a_i = ContactArmT<T>(c.r_i, c.overlap, n);
  const V3<T> a_j = ContactArmT<T>(c.r_j, c.overlap, -n);
  const V3<T> v_rel = PointVelocityT<T>(c.v_i, c.w_i, a_i) - PointVelocityT<T>(c.v_j, c.w_j, a_j);
  const T v_n = Dot(v_rel, n);
  const V3<T> v_t = v_rel - v_n * n;

  const T c_n = kTsuji * p.alpha * Sqrt(k_n * c.m_eff);  // [N s/m], ≤ 0
  const T c_t = c_n * p.sqrt_kt_kn;                      // 2 sqrt(5/6) α sqrt(k_t m*)
  const T f_el = (2.0 / 3.0) * k_n * c.overlap;          // = (4/3) E* sqrt(r*) ξ^1.5
  const T f_n = f_el + c_n * v_n;

  // Rotate the stored spring into the tangent plane, keeping its length (a zero spring, or
  // one along n, has no direction to keep).
  V3<T> xi = *spring;
  const T len2_old = Norm2(xi);
  const V3<T> xi_plane = xi - Dot(xi, n) * n;
  const T len2_new = Norm2(xi_plane);
  xi = Select(len2_old > 0.0, Select(len2_new > 0.0, Sqrt(len2_old / len2_new) * xi_plane, none),
              xi);
  xi += dt * v_t;

  const V3<T> f_s = -k_t * xi;
  const V3<T> f_d = c_t * v_t;
  V3<T> f_t;
  if (p.tangential_limit == TangentialLimitRule::kTotal) {
    const T f_lim = p.mu_s * Select(f_n > 0.0, f_n, zero);
    const V3<T> f_total = f_s + f_d;
    const T ft2 = Norm2(f_total);
    const auto sliding = ft2 > f_lim * f_lim;
    // Sliding: the total force is capped; the spring carries what the dashpot does not.
    const V3<T> f_cap = (f_lim / Sqrt(ft2)) * f_total;
    const V3<T> f_spring = f_cap - f_d;
    // Reset to −(F_t − F_d)/k_t, except where that spring force would oppose F_t (the
    // dashpot alone exceeds the limit: contact onset, the attractive tail): then the spring
    // is emptied. Kept, such a spring grows with k_t ∝ sqrt(ξ_n) faster than the dashpot
    // (∝ ξ_n^¼) and turns the friction force along the slip a few steps later (measured:
    // 10 % of the steps of a 45° impact at C_r = 0.5, tangential impulse 13 % below μ J_n).
    V3<T> xi_slide = Select(Dot(f_spring, f_cap) > 0.0, (-1.0 / k_t) * f_spring, none);
    xi_slide -= Dot(xi_slide, n) * n;
    f_t = Select(sliding, f_cap, f_total);
    xi = Select(sliding, xi_slide, xi);
  } else {
    const T fs2 = Norm2(f_s);
    const T f_lim = p.mu_s * Abs(f_n);
    const auto sticking = fs2 <= f_lim * f_lim;
    const V3<T> f_slide = (f_lim / Sqrt(fs2)) * f_s;
    f_t = Select(sticking, f_s + f_d, f_slide);
    xi = Select(sticking, xi, (-1.0 / k_t) * f_slide);
  }
  *spring = xi;

  const bool radius_arm = p.arm == ContactArmRule::kRadius;
  const V3<T> b_i = radius_arm ? -c.r_i * n : a_i;
  const V3<T> b_j = radius_arm ? c.r_j * n : a_j;
  ContactLoadsT<T> out;
  out.normal_elastic = f_el;
  out.force_i = f_n * n + f_t;
  out.moment_i = Cross(b_i, f_t);
  out.moment_j = Cross(b_j, -f_t);
  const T roll = p.mu_r * f_el;
  const auto rolls = roll > 0.0;
  const T wi2 = Norm2(c.w_i);
  out.moment_i = Select(And(rolls, wi2 > 0.0), out.moment_i - (roll * c.r_i / Sqrt(wi2)) * c.w_i,
                        out.moment_i);
  const T wj2 = Norm2(c.w_j);
  out.moment_j = Select(And(And(rolls, wj2 > 0.0), c.r_j > 0.0),
                        out.moment_j - (roll * c.r_j / Sqrt(wj2)) * c.w_j, out.moment_j);
  return out;
}

// Scalar form (host, CUDA, tests): the same function at T = double.
BPMCAL_HD BPMCAL_INLINE ContactLoads HertzMindlinContact(const ContactParams& p,
                                                         const ContactKinematics& c, double dt,
                                                         Vec3* spring) {
  return HertzMindlinContactT<double>(p, c, dt, spring);
}

}  // namespace bpmcal
