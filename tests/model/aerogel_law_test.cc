// The Dosta aerogel normal law on every branch, along strain paths that load, unload and
// reload. Every expected value is computed by hand in the comment next to it (physics.md §2.2);
// tolerance 1e-15 absolute (the hand values are exact decimal sums of a few terms, so only
// double rounding of ~1e-17 separates them).
#include "solver/model/aerogel_law.h"

#include <gtest/gtest.h>

namespace bpmcal {
namespace {

constexpr double kTol = 1e-15;

// Table 2 compression side; tension defaults of physics.md (0.05, 0, 0.1, 0.5).
AerogelParams Table2() {
  AerogelParams p;
  p.yield_strain = 0.0352;
  p.softening_ratio = -0.9;
  p.interlocking_ratio = 30.0;
  return p;
}

TEST(AerogelLaw, CompressionYieldSofteningRatchetInterlocking) {
  const AerogelParams p = Table2();
  AerogelState s;
  // Elastic: f = ε − ε_p = −0.02 − 0.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.02, &s), -0.02, kTol);
  EXPECT_EQ(s.state, kBondIntact);
  // Softening at ε = −0.04: over = ε + ε_y = −0.0048; f = −0.0352 + (−0.9)(−0.0048) = −0.03088;
  // ε_p = over (1 − β) = −0.0048 × 1.9 = −0.00912.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.04, &s), -0.03088, kTol);
  EXPECT_NEAR(s.plastic_strain, -0.00912, kTol);
  // Unloading to ε = −0.038 (< −ε_y) retraces the softening line: over = −0.0028,
  // f = −0.0352 + 0.00252 = −0.03268, ε_p = −0.0028 × 1.9 = −0.00532.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.038, &s), -0.03268, kTol);
  EXPECT_NEAR(s.plastic_strain, -0.00532, kTol);
  // Unloading into the elastic range, ε = −0.03: f = ε − ε_p = −0.03 + 0.00532 = −0.02468.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.03, &s), -0.02468, kTol);
  EXPECT_EQ(s.state, kBondIntact);
  // Reloading past yield, ε = −0.06: over = −0.0248, f = −0.0352 + 0.02232 = −0.01288.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.06, &s), -0.01288, kTol);
  // ε = −0.08: over = −0.0448, f = −0.0352 + 0.04032 = +0.00512 ≥ 0 -> softened to zero:
  // quasi_broken_compression, ε_p = ε = −0.08, f = 0.
  EXPECT_EQ(AerogelNormalLaw(p, -0.08, &s), 0.0);
  EXPECT_EQ(s.state, kBondQuasiBrokenCompression);
  EXPECT_EQ(s.plastic_strain, -0.08);
  // Further compaction ratchets ε_p: ε = −0.09 -> ε_p = −0.09, f = 30 × 0 = 0.
  EXPECT_EQ(AerogelNormalLaw(p, -0.09, &s), 0.0);
  EXPECT_EQ(s.plastic_strain, -0.09);
  // Opening again (interlocking): ε = −0.085 -> f = 30 (−0.085 + 0.09) = 0.15.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.085, &s), 0.15, 1e-14);
  EXPECT_EQ(s.plastic_strain, -0.09);
  // Recompaction below ε_p: ε = −0.095 -> ε_p = −0.095, f = 0 (no compressive resistance).
  EXPECT_EQ(AerogelNormalLaw(p, -0.095, &s), 0.0);
  // ε = −0.094 -> f = 30 × 0.001 = 0.03.
  EXPECT_NEAR(AerogelNormalLaw(p, -0.094, &s), 0.03, 1e-14);
  EXPECT_EQ(s.state, kBondQuasiBrokenCompression);
}

TEST(AerogelLaw, TensionPlateauAndElasticUnloading) {
  const AerogelParams p = Table2();  // ε_yt = 0.05, β_t = 0
  AerogelState s;
  EXPECT_NEAR(AerogelNormalLaw(p, 0.03, &s), 0.03, kTol);  // elastic: f = ε
  // ε = 0.07 > ε_yt: f = 0.05 + 0 × 0.02 = 0.05 (plateau); ε_p = 0.02 × (1 − 0) = 0.02.
  EXPECT_NEAR(AerogelNormalLaw(p, 0.07, &s), 0.05, kTol);
  EXPECT_NEAR(s.plastic_strain, 0.02, kTol);
  // ε = 0.06 (> ε_yt, so still the tension line): f = 0.05, ε_p = 0.01.
  EXPECT_NEAR(AerogelNormalLaw(p, 0.06, &s), 0.05, kTol);
  EXPECT_NEAR(s.plastic_strain, 0.01, kTol);
  // Elastic unloading, ε = 0.04: f = 0.04 − 0.01 = 0.03; into compression, ε = −0.01:
  // f = −0.01 − 0.01 = −0.02.
  EXPECT_NEAR(AerogelNormalLaw(p, 0.04, &s), 0.03, kTol);
  EXPECT_NEAR(AerogelNormalLaw(p, -0.01, &s), -0.02, kTol);
  EXPECT_EQ(s.state, kBondIntact);
}

TEST(AerogelLaw, TensionSofteningToQuasiBrokenTension) {
  AerogelParams p = Table2();
  p.tension_softening_ratio = -0.5;
  AerogelState s;
  // ε = 0.09: over = 0.04, f = 0.05 − 0.5 × 0.04 = 0.03, ε_p = 0.04 × 1.5 = 0.06.
  EXPECT_NEAR(AerogelNormalLaw(p, 0.09, &s), 0.03, kTol);
  EXPECT_NEAR(s.plastic_strain, 0.06, kTol);
  // ε = 0.16: over = 0.11, f = 0.05 − 0.055 = −0.005 ≤ 0 -> quasi_broken_tension, ε_p = 0.16.
  EXPECT_EQ(AerogelNormalLaw(p, 0.16, &s), 0.0);
  EXPECT_EQ(s.state, kBondQuasiBrokenTension);
  // Further opening ratchets: ε = 0.18 -> ε_p = 0.18, f = 0 (no tensile resistance).
  EXPECT_EQ(AerogelNormalLaw(p, 0.18, &s), 0.0);
  // Closing: ε = 0.17 -> f = 0.1 × (0.17 − 0.18) = −0.001 (interlocking in compression).
  EXPECT_NEAR(AerogelNormalLaw(p, 0.17, &s), -0.001, kTol);
  EXPECT_EQ(s.plastic_strain, 0.18);
}

TEST(AerogelLaw, RemovalWhenForceStrainExceedsBreakStrain) {
  AerogelParams p = Table2();
  p.break_strain = 0.02;
  AerogelState s;
  EXPECT_NEAR(AerogelNormalLaw(p, 0.01, &s), 0.01, kTol);  // f = 0.01 ≤ ε_bt: intact
  // ε = 0.03: f = 0.03 > ε_bt = 0.02 -> removed, f = 0.
  EXPECT_EQ(AerogelNormalLaw(p, 0.03, &s), 0.0);
  EXPECT_EQ(s.state, kBondRemoved);
  // Removed for good: back at ε = 0.01 the law still gives 0.
  EXPECT_EQ(AerogelNormalLaw(p, 0.01, &s), 0.0);
  EXPECT_EQ(s.state, kBondRemoved);
}

TEST(AerogelLaw, ElasticOnlyNeverYields) {
  AerogelParams p = Table2();
  p.elastic_only = true;
  AerogelState s;
  // f = ε on both sides, far beyond both yield strains; no state change.
  EXPECT_EQ(AerogelNormalLaw(p, -0.5, &s), -0.5);
  EXPECT_EQ(AerogelNormalLaw(p, 0.7, &s), 0.7);
  EXPECT_EQ(s.state, kBondIntact);
  EXPECT_EQ(s.plastic_strain, 0.0);
}

}  // namespace
}  // namespace bpmcal
