// Packed beds (physics.md §1 "Packed beds", §3): placement, settling, and die compaction of a
// small bed of 8 coarse beads (tests/fixtures/beds/bed8.json: 14 particles of 0.5 mm per
// 3.28 mm bead, an 8 mm die). The compaction tests start from the committed bed file
// tests/fixtures/beds/bed8.bpmbed, which `bpmcal-sim bed prepare bed8.json` writes (the
// preparation test checks that the code still produces exactly these bytes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "common/formats/bed_file.h"
#include "common/formats/bed_params.h"
#include "common/formats/sha256.h"
#include "common/formats/spec_file.h"
#include "common/formats/system_resolve.h"
#include "physics_testing.h"
#include "solver/backend/backend.h"
#include "solver/scenario/bed.h"
#include "solver/structure/bed_placement.h"

namespace bpmcal {
namespace {

using physics_testing::ReportValue;

const std::string kFixtures = std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/beds/";

v1::BedSpec LoadBedSpec() {
  absl::StatusOr<std::string> text = ReadFileToString(kFixtures + "bed8.json");
  EXPECT_TRUE(text.ok()) << text.status();
  v1::BedSpec spec;
  EXPECT_TRUE(ParseJson(*text, "bed.", &spec).ok());
  return spec;
}

TEST(BedPlacement, CentresKeepTheirDistanceAndStayInTheDie) {
  absl::StatusOr<BedParams> p = ResolveBed(LoadBedSpec());
  ASSERT_TRUE(p.ok()) << p.status();
  p->beads = 6;
  absl::StatusOr<std::vector<Vec3>> c = PlaceBeadCentres(*p);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->size(), 6u);
  const double d = p->bead.diameter_m;
  for (std::size_t a = 0; a < c->size(); ++a) {
    const Vec3 x = (*c)[a];
    EXPECT_LE(std::hypot(x.x, x.y), p->die_radius_m - d / 2);
    EXPECT_GE(x.z, d / 2);
    EXPECT_LE(x.z, p->generation_height_m - d / 2);
    for (std::size_t b = 0; b < a; ++b) EXPECT_GE(Norm((*c)[b] - x), d);
  }
  // An impossible request is refused, naming the field to change.
  p->beads = 40;
  absl::StatusOr<std::vector<Vec3>> full = PlaceBeadCentres(*p);
  ASSERT_FALSE(full.ok());
  EXPECT_NE(full.status().message().find("generation_height_m"), std::string::npos);
}

TEST(BedPlacement, RandomRotationKeepsLengths) {
  const double u[3] = {0.3, 0.7, 0.1};
  const Vec3 a{1e-3, -2e-3, 0.5e-3}, b{-0.7e-3, 0.2e-3, 1.1e-3};
  const Vec3 ra = RotateUniform(u, a), rb = RotateUniform(u, b);
  EXPECT_NEAR(Norm(ra), Norm(a), 1e-18);
  EXPECT_NEAR(Norm(ra - rb), Norm(a - b), 1e-18);
  EXPECT_NEAR(Dot(ra, rb), Dot(a, b), 1e-21);  // angles too: a rotation, not a reflection
  EXPECT_GT(Norm(ra - a), 1e-4);               // and not the identity
}

// Settling: below the threshold, inside the die, above the floor, a plausible height, and the
// same spec gives the same bits with 1 and 2 threads (and the committed fixture's bits).
TEST(BedPrepare, SmallBedSettlesInsideTheDieDeterministically) {
  const v1::BedSpec spec = LoadBedSpec();
  RunOptions one;
  one.threads = 1;
  one.exact_threads = true;
  absl::StatusOr<PreparedBed> a = PrepareBed(spec, physics_testing::OnTestBackend(one));
  ASSERT_TRUE(a.ok()) << a.status();
  const v1::BedFacts& f = a->bed.facts();
  EXPECT_TRUE(f.settled());
  EXPECT_LT(f.kinetic_energy_per_particle_j(), f.threshold_j());
  EXPECT_EQ(f.beads(), 8u);
  EXPECT_EQ(f.particles(), 8u * 14u);
  const double r_die = spec.die_diameter_m() / 2, r = spec.bead().particle_radius_m();
  // Walls are soft (Hertz): a particle may press into them by a small overlap. Under the weight
  // of a bed of 8 beads (~5e-5 N) the Hertz overlap is far below 1 % of r.
  for (const v1::Particle& q : a->bed.scene().particles()) {
    const double rad = std::hypot(q.position_m().x(), q.position_m().y());
    EXPECT_LE(rad + q.radius_m(), r_die + 0.01 * r);
    EXPECT_GE(q.position_m().z() - q.radius_m(), -0.01 * r);
  }
  // Height: the beads have fallen (H0 below the generation height), the bed is at least one
  // bead high, and the envelopes fill the die between random loose packing in a narrow tube
  // (D/d = 2.4: about 0.45, wall effect) and random close packing (0.64): bounds 0.35 .. 0.64.
  EXPECT_LT(f.height_max_m(), f.generation_height_m());
  EXPECT_GT(f.height_max_m(), spec.bead().diameter_m());
  EXPECT_LE(f.height_p95_m(), f.height_max_m());
  EXPECT_GT(f.bead_solid_fraction(), 0.35);
  EXPECT_LT(f.bead_solid_fraction(), 0.64);
  ReportValue("bed8 H0 [m]", f.height_max_m());
  ReportValue("bed8 envelope solid fraction", f.bead_solid_fraction());

  RunOptions two;
  two.threads = 2;
  two.exact_threads = true;
  absl::StatusOr<PreparedBed> b = PrepareBed(spec, physics_testing::OnTestBackend(two));
  ASSERT_TRUE(b.ok()) << b.status();
  const std::string bytes = SerializeBedFile(a->bed);
  EXPECT_EQ(bytes, SerializeBedFile(b->bed)) << "1 and 2 threads gave different beds";
  absl::StatusOr<std::string> fixture = ReadFileToString(kFixtures + "bed8.bpmbed");
  ASSERT_TRUE(fixture.ok());
  EXPECT_EQ(Sha256Hex(bytes), Sha256Hex(*fixture))
      << "the preparation no longer gives tests/fixtures/beds/bed8.bpmbed; if intended, "
         "regenerate it with bpmcal-sim bed prepare tests/fixtures/beds/bed8.json";
}

// The compaction spec of the fixture bed, at piston speed v and die-wall friction mu.
v1::SimulationSpec Compaction(double v, double mu, double max_strain) {
  absl::StatusOr<std::string> text = ReadFileToString(kFixtures + "compact8.json");
  EXPECT_TRUE(text.ok());
  v1::SimulationSpec spec;
  EXPECT_TRUE(ParseJson(*text, "", &spec).ok());
  spec.mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(v);
  spec.mutable_scene()->mutable_wall_contact()->set_sliding_friction(mu);
  spec.mutable_scenario()->mutable_stop()->set_max_strain(max_strain);
  absl::StatusOr<v1::Bed> bed = LoadBedFile(kFixtures + "bed8.bpmbed");
  EXPECT_TRUE(bed.ok()) << bed.status();
  absl::StatusOr<v1::SimulationSpec> merged = MergeBed(spec, *bed, "fixture");
  EXPECT_TRUE(merged.ok()) << merged.status();
  return *merged;
}

TEST(BedCompaction, StressAndStrainFollowFromForceAndDisplacement) {
  const v1::SimulationSpec spec = Compaction(0.05, 0.5, 0.1);
  absl::StatusOr<v1::Bed> bed = LoadBedFile(kFixtures + "bed8.bpmbed");
  ASSERT_TRUE(bed.ok());
  const double d = bed->facts().die_diameter_m(), h0 = bed->facts().height_max_m();
  EXPECT_EQ(spec.scenario().compaction().die_diameter_m(), d);
  EXPECT_EQ(spec.scenario().compaction().bed_height_m(), h0);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec, physics_testing::OnTestBackend());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->facts().stop_reason(), v1::STOP_REASON_STRAIN);
  ASSERT_GT(r->curve_size(), 100);
  // Definitions (physics.md §3): stress = F / (pi D^2 / 4), strain = displacement / H0,
  // evaluated once per point: equal to the last bit.
  const double area = 0.25 * M_PI * d * d;
  for (const v1::CurvePoint& p : r->curve()) {
    EXPECT_EQ(p.stress_pa(), p.piston_force_n() / area);
    EXPECT_EQ(p.strain(), p.displacement_m() / h0);
  }
  EXPECT_GE(r->curve(r->curve_size() - 1).strain(), 0.1);
  // Bead deformation: one entry per bead, mean and max consistent with the entries, beads
  // compressed at the end (the bed is 10 % shorter).
  ASSERT_EQ(r->bead_initial_extent_m_size(), 8);
  ASSERT_GT(r->beads_size(), 10);
  const v1::BeadDeformationSample& last = r->beads(r->beads_size() - 1);
  ASSERT_EQ(last.compression_m_size(), 8);
  double sum = 0, mx = -1;
  for (double c : last.compression_m()) sum += c, mx = std::max(mx, c);
  EXPECT_DOUBLE_EQ(last.mean_compression_m(), sum / 8);
  EXPECT_EQ(last.max_compression_m(), mx);
  EXPECT_GT(last.mean_compression_m(), 0.0);
  ReportValue("bed8 mean bead compression at 10 % strain [m]", last.mean_compression_m());
}

// Force balance of the quasi-static compaction (gravity off): piston = bottom + die wall.
// Instantaneous forces fluctuate by a few % at stick-slip events, so the balance is checked on
// the sum over the loading window (points with force >= 10 % of the peak) within 1 %, and at
// 90 % of the individual points within 1 %.
struct Balance {
  double imbalance = 0.0;  // |sum(P - B - D)| / sum(P)
  double p90 = 0.0;        // 90th percentile of |P - B - D| / P
  double die_share = 0.0;  // sum(D) / sum(P)
};
Balance MeasureBalance(const v1::SimulationResult& r) {
  double peak = 0;
  for (const v1::CurvePoint& p : r.curve()) peak = std::max(peak, p.piston_force_n());
  double sp = 0, se = 0, sd = 0;
  std::vector<double> rel;
  for (const v1::CurvePoint& p : r.curve()) {
    if (p.piston_force_n() < 0.1 * peak) continue;
    const double e = p.piston_force_n() - p.bottom_force_n() - p.die_wall_force_n();
    sp += p.piston_force_n(), se += e, sd += p.die_wall_force_n();
    rel.push_back(std::abs(e) / p.piston_force_n());
  }
  std::sort(rel.begin(), rel.end());
  Balance b;
  b.imbalance = std::abs(se) / sp;
  b.p90 = rel.empty() ? 1.0 : rel[static_cast<std::size_t>(0.9 * rel.size())];
  b.die_share = sd / sp;
  return b;
}

TEST(BedCompaction, WithoutWallFrictionTheBottomCarriesThePistonForce) {
  absl::StatusOr<v1::SimulationResult> r =
      RunSimulation(Compaction(0.01, 0.0, 0.2), physics_testing::OnTestBackend());
  ASSERT_TRUE(r.ok()) << r.status();
  const Balance b = MeasureBalance(*r);
  EXPECT_LT(b.imbalance, 0.01);
  EXPECT_LT(b.p90, 0.01);
  EXPECT_LT(std::abs(b.die_share), 1e-9);  // a frictionless wall carries no vertical load
  ReportValue("bed8 mu_wall 0: |sum(P - B)| / sum(P)", b.imbalance);
}

TEST(BedCompaction, WithWallFrictionPistonEqualsBottomPlusDieWall) {
  absl::StatusOr<v1::SimulationResult> r =
      RunSimulation(Compaction(0.01, 0.5, 0.2), physics_testing::OnTestBackend());
  ASSERT_TRUE(r.ok()) << r.status();
  const Balance b = MeasureBalance(*r);
  EXPECT_LT(b.imbalance, 0.01);
  EXPECT_LT(b.p90, 0.01);
  // The die wall carries more than the 1 % tolerance, so a balance without it would fail: the
  // test is not vacuous.
  EXPECT_GT(b.die_share, 0.01);
  ReportValue("bed8 mu_wall 0.5: |sum(P - B - D)| / sum(P)", b.imbalance);
  ReportValue("bed8 mu_wall 0.5: die-wall share of the piston force", b.die_share);
}

// |F_t| <= mu F_n at every die-wall contact and step (physics.md §2.1, the TOTAL rule), while
// a piston drives the bed into the wall. Drives the CPU backend directly to see each contact.
TEST(BedCompaction, DieWallContactsObeyCoulombAtEveryStep) {
  const double mu = 0.5;
  v1::SimulationSpec spec = Compaction(0.05, mu, 0.1);
  v1::Scene scene = spec.scene();
  double top = 0;
  for (const v1::Particle& q : scene.particles())
    top = std::max(top, q.position_m().z() + q.radius_m());
  v1::Wall* piston = scene.add_walls();
  piston->set_name("piston");
  piston->set_material(1);
  piston->mutable_plane()->mutable_point_m()->set_z(top);
  piston->mutable_plane()->mutable_normal()->set_z(-1.0);
  piston->mutable_velocity_m_s()->set_z(-0.05);
  absl::StatusOr<SystemSpec> resolved = ResolveScene(scene);
  ASSERT_TRUE(resolved.ok()) << resolved.status();
  resolved->time_step_s = spec.scenario().time_step_s();
  resolved->skin_m = 5e-5;
  resolved->domain_min = {-0.01, -0.01, -0.01};
  resolved->domain_max = {0.01, 0.01, 0.02};
  BackendOptions opt;
  opt.threads = 1;
  absl::StatusOr<std::unique_ptr<Backend>> sys = CreateCpuBackend(*resolved, opt);
  ASSERT_TRUE(sys.ok()) << sys.status();
  int die = -1;
  for (int w = 0; w < scene.walls_size(); ++w)
    if (scene.walls(w).name() == "die") die = w;
  ASSERT_GE(die, 0);
  const int steps = static_cast<int>(0.1 * 6.5e-3 / 0.05 / resolved->time_step_s);  // ~10 % strain
  std::uint64_t contacts = 0, sliding = 0;
  double worst = 0;
  std::vector<ContactRecord> records;
  AdvanceRequest one;
  one.max_steps = 1;
  for (int k = 0; k < steps; ++k) {
    const AdvanceResult adv = (*sys)->Advance(one);
    ASSERT_LT(adv.diverged_particle, 0) << adv.cause;
    (*sys)->ReadContacts(&records);
    for (const ContactRecord& c : records) {
      if (c.wall != die) continue;
      const double fn = Dot(c.normal_force, c.normal);
      const double ft = Norm(c.tangential_force);
      ++contacts;
      // Round-off slack: the capped force is scaled to the limit in double precision.
      ASSERT_LE(ft, mu * std::max(fn, 0.0) * (1 + 1e-12) + 1e-18)
          << "step " << k << " particle " << c.i;
      if (fn > 0) worst = std::max(worst, ft / (mu * fn));
      if (fn > 0 && ft > mu * fn * (1 - 1e-9)) ++sliding;
    }
  }
  EXPECT_GT(contacts, 1000u);
  EXPECT_GT(sliding, 0u);  // some contacts do slide: the bound is reached, not just respected
  ReportValue("bed8 die-wall contact-steps", static_cast<double>(contacts));
  ReportValue("bed8 die-wall contact-steps at the Coulomb limit", static_cast<double>(sliding));
}

}  // namespace
}  // namespace bpmcal
