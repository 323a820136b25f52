// The Dosta aerogel normal law of a bond (physics.md §2.2; Dosta et al. 2019, Molecules
// 24:2543, as extended by Alves et al.): the dimensionless normal "force strain" f(ε) such that
// the bond's normal force on particle i is F_nb = −E_b A f(ε) n (tension positive).
//
// Symbols (all dimensionless): ε = (L − L0)/L0 the bond strain; ε_p the plastic strain;
// ε_y > 0 compressive yield strain; β ≤ 0 softening ratio; α_b ≥ 0 interlocking ratio; ε_yt > 0,
// β_t ≤ 0, α_bt ≥ 0 their tension mirrors; ε_bt > 0 the removal (break) threshold on f.
//
// Written once for the CPU and CUDA backends: no std::, no allocation, no exceptions.
#pragma once

#include <cstdint>

#include "solver/model/hd.h"
#include "solver/model/real.h"

namespace bpmcal {

// Values match bpmcal::v1::BondState.
enum : std::uint8_t {
  kBondIntact = 0,
  kBondQuasiBrokenCompression = 1,
  kBondQuasiBrokenTension = 2,
  kBondRemoved = 3,
};

struct AerogelParams {
  double yield_strain = 0.0352;             // ε_y
  double softening_ratio = -0.9;            // β
  double interlocking_ratio = 30.0;         // α_b
  double tension_yield_strain = 0.05;       // ε_yt
  double tension_softening_ratio = 0.0;     // β_t
  double tension_interlocking_ratio = 0.1;  // α_bt
  double break_strain = 0.5;                // ε_bt
  bool elastic_only = false;                // f = ε, no state change (bed settling)
};

// Per-bond state of the law: s and ε_p (physics.md §2.2).
struct AerogelState {
  std::uint8_t state = kBondIntact;
  double plastic_strain = 0.0;  // ε_p
};

// Evaluates f(ε) and advances the state (s, ε_p) by one strain increment; T is double or a
// SIMD pack (real.h), the state s is carried as a T holding 0..3 (the enum values above).
// Branches (first match wins), with ε the current strain:
//   elastic_only:                  f = ε                                   (no state change)
//   removed:                       f = 0
//   intact, ε < −ε_y (softening):  ε_p = (ε + ε_y)(1 − β);  f = −ε_y + β(ε + ε_y) = ε − ε_p
//                                  if f ≥ 0: s = quasi_broken_compression, ε_p = ε, f = 0
//                                  (unloading while ε < −ε_y retraces this line, as MUSEN's
//                                  ModelSBAerogel: the branch is a function of ε alone)
//   intact, ε > ε_yt (tension):    ε_p = (ε − ε_yt)(1 − β_t); f = ε_yt + β_t(ε − ε_yt) = ε − ε_p
//                                  if f ≤ 0: s = quasi_broken_tension, ε_p = ε, f = 0
//   intact, −ε_y ≤ ε ≤ ε_yt:       f = ε − ε_p  (elastic with the stored plastic strain)
//   intact and then f > ε_bt:      s = removed, f = 0 (for good)
//   quasi_broken_compression:      ε_p = min(ε_p, ε); f = α_b (ε − ε_p) ≥ 0  (ratchet +
//                                  interlocking: no compressive resistance, tension stiffness
//                                  α_b E_b A / L0 as soon as the gap opens again)
//   quasi_broken_tension:          ε_p = max(ε_p, ε); f = α_bt (ε − ε_p) ≤ 0
// Written branch-free (every branch is evaluated and Select picks one), so SIMD lanes follow
// exactly the scalar path. Non-finite ε gives a non-finite f (the divergence check catches it).
template <class T>
BPMCAL_HD BPMCAL_INLINE T AerogelLaw(const AerogelParams& p, T eps, T* state, T* plastic) {
  if (p.elastic_only) return eps;
  const T s = *state, ep = *plastic;
  const T zero(0.0);
  // Intact branches.
  const T over_c = eps + p.yield_strain;  // < 0 on the softening branch
  const T ep_c = over_c * (1.0 - p.softening_ratio);
  const T f_c = -p.yield_strain + p.softening_ratio * over_c;
  const T over_t = eps - p.tension_yield_strain;  // > 0 on the tension branch
  const T ep_t = over_t * (1.0 - p.tension_softening_ratio);
  const T f_t = p.tension_yield_strain + p.tension_softening_ratio * over_t;
  const auto soft = eps < -p.yield_strain;
  const auto ten = And(Not(soft), eps > p.tension_yield_strain);
  const auto to_qbc = And(soft, f_c >= 0.0);
  const auto to_qbt = And(ten, f_t <= 0.0);
  const auto to_qb = Or(to_qbc, to_qbt);
  T f_i = Select(soft, f_c, Select(ten, f_t, eps - ep));
  T ep_i = Select(soft, ep_c, Select(ten, ep_t, ep));
  ep_i = Select(to_qb, eps, ep_i);
  f_i = Select(to_qb, zero, f_i);
  const auto to_removed = And(Not(to_qb), f_i > p.break_strain);
  f_i = Select(to_removed, zero, f_i);
  const T s_i = Select(to_qbc, T(double(kBondQuasiBrokenCompression)),
                       Select(to_qbt, T(double(kBondQuasiBrokenTension)),
                              Select(to_removed, T(double(kBondRemoved)), T(double(kBondIntact)))));
  // Quasi-broken branches: ratchet of ε_p, then interlocking.
  const T ep_qc = Select(eps < ep, eps, ep);
  const T ep_qt = Select(eps > ep, eps, ep);
  const T f_qc = p.interlocking_ratio * (eps - ep_qc);
  const T f_qt = p.tension_interlocking_ratio * (eps - ep_qt);
  const auto intact = s == double(kBondIntact);
  const auto qbc = s == double(kBondQuasiBrokenCompression);
  const auto qbt = s == double(kBondQuasiBrokenTension);
  *plastic = Select(intact, ep_i, Select(qbc, ep_qc, Select(qbt, ep_qt, ep)));
  *state = Select(intact, s_i, s);
  return Select(intact, f_i, Select(qbc, f_qc, Select(qbt, f_qt, zero)));
}

// Scalar form over AerogelState (never null); same law, same bits.
BPMCAL_HD BPMCAL_INLINE double AerogelNormalLaw(const AerogelParams& p, double eps,
                                                AerogelState* s) {
  double state = s->state;
  const double f = AerogelLaw(p, eps, &state, &s->plastic_strain);
  s->state = static_cast<std::uint8_t>(state);
  return f;
}

}  // namespace bpmcal
