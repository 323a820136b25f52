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

namespace bpmcal {

// Values match bpmcal::v1::BondState.
enum : std::uint8_t {
  kBondIntact = 0,
  kBondQuasiBrokenCompression = 1,
  kBondQuasiBrokenTension = 2,
  kBondRemoved = 3,
};

struct AerogelParams {
  double yield_strain = 0.0352;          // ε_y
  double softening_ratio = -0.9;         // β
  double interlocking_ratio = 30.0;      // α_b
  double tension_yield_strain = 0.05;    // ε_yt
  double tension_softening_ratio = 0.0;  // β_t
  double tension_interlocking_ratio = 0.1;  // α_bt
  double break_strain = 0.5;             // ε_bt
  bool elastic_only = false;             // f = ε, no state change (bed settling)
};

// Per-bond state of the law: s and ε_p (physics.md §2.2).
struct AerogelState {
  std::uint8_t state = kBondIntact;
  double plastic_strain = 0.0;  // ε_p
};

// Evaluates f(ε) and advances `s` (never null) by one strain increment.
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
// Non-finite ε gives a non-finite f (the caller's divergence check catches it).
BPMCAL_HD BPMCAL_INLINE double AerogelNormalLaw(const AerogelParams& p, double eps,
                                                AerogelState* s) {
  if (p.elastic_only) return eps;
  switch (s->state) {
    case kBondIntact: {
      double f;
      if (eps < -p.yield_strain) {
        const double over = eps + p.yield_strain;  // < 0
        s->plastic_strain = over * (1.0 - p.softening_ratio);
        f = -p.yield_strain + p.softening_ratio * over;
        if (f >= 0.0) {
          s->state = kBondQuasiBrokenCompression;
          s->plastic_strain = eps;
          return 0.0;
        }
      } else if (eps > p.tension_yield_strain) {
        const double over = eps - p.tension_yield_strain;  // > 0
        s->plastic_strain = over * (1.0 - p.tension_softening_ratio);
        f = p.tension_yield_strain + p.tension_softening_ratio * over;
        if (f <= 0.0) {
          s->state = kBondQuasiBrokenTension;
          s->plastic_strain = eps;
          return 0.0;
        }
      } else {
        f = eps - s->plastic_strain;
      }
      if (f > p.break_strain) {
        s->state = kBondRemoved;
        return 0.0;
      }
      return f;
    }
    case kBondQuasiBrokenCompression:
      if (eps < s->plastic_strain) s->plastic_strain = eps;
      return p.interlocking_ratio * (eps - s->plastic_strain);
    case kBondQuasiBrokenTension:
      if (eps > s->plastic_strain) s->plastic_strain = eps;
      return p.tension_interlocking_ratio * (eps - s->plastic_strain);
    default:
      return 0.0;
  }
}

}  // namespace bpmcal
