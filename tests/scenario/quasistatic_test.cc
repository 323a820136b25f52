// Quasi-static checks (solver/scenario/quasistatic.h, rate_check.h, Backend::Energies) against
// values derived by hand in each test; docs/validation.md states the definitions.
#include "solver/scenario/quasistatic.h"

#include <cmath>
#include <limits>

#include "common/formats/spec_file.h"
#include "common/formats/system_resolve.h"
#include "gtest/gtest.h"
#include "solver/backend/backend.h"
#include "solver/scenario/rate_check.h"
#include "solver/scenario/run.h"
#include "tests/scenario/scenario_testing.h"

namespace bpmcal {
namespace {

using scenario_testing::AddParticle;
using scenario_testing::BaseScene;
using scenario_testing::SetVec;

constexpr double kE = 1e7, kNu = 0.25, kRho = 1000.0;  // BaseScene's material 0

std::unique_ptr<Backend> Make(const v1::Scene& scene) {
  absl::StatusOr<SystemSpec> spec = ResolveScene(scene);
  EXPECT_TRUE(spec.ok()) << spec.status();
  if (!spec.ok()) return nullptr;
  spec->time_step_s = 1e-8;
  spec->skin_m = 1e-5;
  spec->domain_min = {-1, -1, -1};
  spec->domain_max = {1, 1, 1};
  BackendOptions opt;
  opt.threads = 1;
  absl::StatusOr<std::unique_ptr<Backend>> sys = CreateCpuBackend(*spec, opt);
  EXPECT_TRUE(sys.ok()) << sys.status();
  return sys.ok() ? *std::move(sys) : nullptr;
}

TEST(Energies, HertzContactAndKineticByHand) {
  const double r = 1e-3, xi = 1e-5;
  v1::Scene s = BaseScene();
  AddParticle(&s, 0, 0, 0, r);
  AddParticle(&s, 2 * r - xi, 0, 0, r);                // a pair at rest overlapping by xi
  v1::Particle* free = AddParticle(&s, 0, 0.5, 0, r);  // far away, moving and spinning
  SetVec(free->mutable_velocity_m_s(), 0.3, 0, -0.4);  // |v| = 0.5 m/s
  SetVec(free->mutable_angular_velocity_rad_s(), 0, 0, 20);
  std::unique_ptr<Backend> sys = Make(s);
  ASSERT_NE(sys, nullptr);
  const SystemEnergies e = sys->Energies();
  // Hertz: 1/E* = 2 (1 - nu^2) / E, r* = r / 2, U = (8/15) E* sqrt(r*) xi^2.5.
  const double e_star = kE / (2 * (1 - kNu * kNu));
  const double u = 8.0 / 15.0 * e_star * std::sqrt(r / 2) * std::pow(xi, 2.5);
  EXPECT_NEAR(e.contact, u, 1e-12 * u);
  // m v^2 / 2 + (2/5 m r^2) w^2 / 2 of the free particle; the pair is at rest.
  const double m = kRho * 4.0 / 3.0 * M_PI * r * r * r;
  const double k = 0.5 * m * 0.25 + 0.5 * 0.4 * m * r * r * 400.0;
  EXPECT_NEAR(e.kinetic, k, 1e-12 * k);
  EXPECT_EQ(e.bond, 0.0);
}

TEST(Energies, StretchedBondByHand) {
  const double r = 1e-4, l0 = 3e-4, eps = 0.01, rb = 5e-5;  // eps below both yield strains
  v1::Scene s = BaseScene();
  AddParticle(&s, 0, 0, 0, r);
  AddParticle(&s, l0 * (1 + eps), 0, 0, r);
  v1::Bond* b = s.add_bonds();
  b->set_i(0);
  b->set_j(1);
  b->set_radius_m(rb);
  b->set_initial_length_m(l0);
  std::unique_ptr<Backend> sys = Make(s);
  ASSERT_NE(sys, nullptr);
  const SystemEnergies e = sys->Energies();
  // Intact, elastic: U = (E_b A / L0) (L - L0)^2 / 2 with E_b = 4e6 (BaseScene), A = pi rb^2.
  const double k = 4e6 * M_PI * rb * rb / l0;
  const double u = 0.5 * k * std::pow(l0 * eps, 2);
  EXPECT_NEAR(e.bond, u, 1e-9 * u);
  EXPECT_EQ(e.contact, 0.0);  // 3.03e-4 apart, radii sum 2e-4
}

TEST(InertialNumber, Formula) {
  // I = gamma_dot d sqrt(rho / p) = 10 * 1e-3 * sqrt(1000 / 1e5) = 1e-3.
  EXPECT_NEAR(InertialNumber(10, 1e-3, 1000, 1e5), 1e-3, 1e-18);
  EXPECT_TRUE(std::isinf(InertialNumber(10, 1e-3, 1000, 0.0)));
}

// One sphere between the bottom plate and a piston at v (created by the compaction).
v1::SimulationSpec OneSphere(double v, double stop_force) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_time_step_s(1e-6);  // well below 2 sqrt(m / k) ~ 5e-5 s at 1 N
  sc->mutable_compaction()->set_piston_velocity_m_s(v);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_stop()->set_max_force_n(stop_force);
  return spec;
}

TEST(QuasiStaticReport, OneSphereByHand) {
  const double r = 1e-3, v = 0.01;
  absl::StatusOr<v1::SimulationResult> res = RunSimulation(OneSphere(v, 0.5));
  ASSERT_TRUE(res.ok()) << res.status();
  const v1::QuasiStaticReport& q = res->quasi_static();
  EXPECT_EQ(q.mean_diameter_m(), 2 * r);
  EXPECT_NEAR(q.density_kg_m3(), kRho, 1e-12 * kRho);
  const double area = M_PI * r * r;  // a bead of height H0 = 2 r: pi (H0/2)^2
  EXPECT_NEAR(q.area_m2(), area, 1e-15 * area);
  ASSERT_GT(q.samples(), 10u);
  // I at the last point from the recorded curve: gap = H0 + initial gap (r/10) - v t.
  const v1::CurvePoint& last = res->curve(res->curve_size() - 1);
  const double gap = 2 * r + 0.1 * r - v * last.time_s();
  const double i_end = v / gap * 2 * r * std::sqrt(kRho * area / last.piston_force_n());
  EXPECT_NEAR(q.inertial_number_end(), i_end, 1e-6 * i_end);
  EXPECT_GE(q.inertial_number_max(), q.inertial_number_end());  // p grows, gap shrinks slowly
  // Energy ratio at the end: the centre moves at v/2 between a fixed and a moving plate of the
  // same material (symmetric overlaps), no spin: E_kin = m (v/2)^2 / 2. Each wall contact holds
  // (2/5) F xi with xi = (3 F / (4 E* sqrt(r)))^(2/3), 1/E* = (1-nu^2)/E + (1-nu_s^2)/E_s.
  const double m = kRho * 4.0 / 3.0 * M_PI * r * r * r;
  const double f = last.piston_force_n();
  const double e_star = 1.0 / ((1 - kNu * kNu) / kE + (1 - 0.09) / 2.1e11);
  const double xi = std::pow(3 * f / (4 * e_star * std::sqrt(r)), 2.0 / 3.0);
  const double ratio = 0.5 * m * 0.25 * v * v / (2 * 0.4 * f * xi);
  // 5 %: the contact damping leaves a small oscillation about the quasi-static state.
  EXPECT_NEAR(q.kinetic_elastic_ratio_end(), ratio, 0.05 * ratio);
  // Imbalance = m a / F, tiny for a slow piston (no gravity in BaseScene).
  EXPECT_LT(q.force_imbalance_end(), 1e-3);
  EXPECT_EQ(q.max_inertial_number(), kDefaultMaxInertialNumber);
  EXPECT_EQ(q.quasi_static(),
            q.inertial_number_max() <= 1e-3 && q.kinetic_elastic_ratio_max() <= 1e-2);
  EXPECT_EQ(res->facts().speed_up().factor(), 1.0);  // recorded even without speed_up
  EXPECT_EQ(res->facts().speed_up().piston_velocity_m_s(), v);
}

TEST(SpeedUp, FactorIsRecordedAndEqualsTheFasterSpec) {
  v1::SimulationSpec spec = OneSphere(0.01, 0.5);
  spec.mutable_scenario()->mutable_stop()->set_max_time_s(0.05);  // scaled by 1/factor
  v1::SimulationSpec sped = spec;
  sped.mutable_scenario()->mutable_speed_up()->set_factor(10);
  absl::StatusOr<v1::SimulationResult> a = RunSimulation(sped);
  ASSERT_TRUE(a.ok()) << a.status();
  const v1::SpeedUpFacts& f = a->facts().speed_up();
  EXPECT_EQ(f.factor(), 10.0);
  EXPECT_FALSE(f.auto_());
  EXPECT_EQ(f.experimental_velocity_m_s(), 0.01);
  EXPECT_DOUBLE_EQ(f.piston_velocity_m_s(), 0.1);
  // Same bits as writing v = 0.1 m/s and max_time 0.005 s by hand.
  v1::SimulationSpec by_hand = spec;
  by_hand.mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(0.01 * 10);
  by_hand.mutable_scenario()->mutable_stop()->set_max_time_s(0.05 / 10);
  absl::StatusOr<v1::SimulationResult> b = RunSimulation(by_hand);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(a->curve_size(), b->curve_size());
  for (int k = 0; k < a->curve_size(); ++k) {
    ASSERT_EQ(a->curve(k).piston_force_n(), b->curve(k).piston_force_n()) << k;
  }
  // A dynamic run cannot be sped up.
  v1::SimulationSpec dyn = sped;
  dyn.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-6);
  EXPECT_EQ(RunSimulation(dyn).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SpeedUp, AutoTakesTheLargestCandidateThatPassesTheGuard) {
  v1::SimulationSpec spec = OneSphere(0.01, 0.2);
  v1::SpeedUp* su = spec.mutable_scenario()->mutable_speed_up();
  su->set_auto_(true);
  su->add_candidates(10);
  su->add_candidates(1000);
  su->set_probe_fraction(0.5);
  // Generous guards: the largest candidate passes at once.
  su->set_max_inertial_number(10);
  su->set_max_kinetic_elastic_ratio(10);
  absl::StatusOr<v1::SimulationResult> loose = RunSimulation(spec);
  ASSERT_TRUE(loose.ok()) << loose.status();
  EXPECT_EQ(loose->facts().speed_up().factor(), 1000.0);
  EXPECT_TRUE(loose->facts().speed_up().auto_());
  ASSERT_EQ(loose->facts().speed_up().probed_factors_size(), 1);
  const double i_1000 = loose->facts().speed_up().probed_inertial_number(0);
  // A guard between the I of factor 1000 and that of factor 10 (I scales ~ with the speed)
  // rejects 1000 and takes 10.
  su->set_max_inertial_number(0.5 * i_1000);
  absl::StatusOr<v1::SimulationResult> mid = RunSimulation(spec);
  ASSERT_TRUE(mid.ok()) << mid.status();
  ASSERT_EQ(mid->facts().speed_up().probed_factors_size(), 2);
  EXPECT_EQ(mid->facts().speed_up().probed_factors(0), 1000.0);
  EXPECT_GT(mid->facts().speed_up().probed_inertial_number(0), 0.5 * i_1000);
  EXPECT_LE(mid->facts().speed_up().probed_inertial_number(1), 0.5 * i_1000);
  EXPECT_EQ(mid->facts().speed_up().factor(), 10.0);
  EXPECT_DOUBLE_EQ(mid->facts().speed_up().piston_velocity_m_s(), 0.1);
  // Nothing passes: the experimental speed.
  su->set_max_inertial_number(1e-12);
  absl::StatusOr<v1::SimulationResult> strict = RunSimulation(spec);
  ASSERT_TRUE(strict.ok()) << strict.status();
  EXPECT_EQ(strict->facts().speed_up().factor(), 1.0);
  EXPECT_EQ(strict->facts().speed_up().probed_factors_size(), 2);
  EXPECT_FALSE(strict->quasi_static().quasi_static());
}

TEST(RSquared, ByHand) {
  const std::vector<double> x = {0, 1, 2, 3}, y = {0, 2, 4, 6};
  EXPECT_EQ(RSquared(x, y, x, y), 1.0);
  // A line sampled elsewhere is interpolated exactly: R^2 = 1 (up to rounding).
  EXPECT_NEAR(RSquared(x, y, {0, 0.5, 3}, {0, 1, 6}), 1.0, 1e-15);
  // Offset c = 1 at all 4 points: SS_res = 4, SS_tot = 4 + 0 ... = (9 + 1 + 1 + 9) = 20.
  EXPECT_NEAR(RSquared(x, y, x, {1, 3, 5, 7}), 1.0 - 4.0 / 20.0, 1e-15);
  // Only the common range counts: other curve on [1, 3] -> reference points 1, 2, 3.
  EXPECT_NEAR(RSquared(x, y, {1, 3}, {3, 7}), 1.0 - 3.0 / 8.0, 1e-15);
  EXPECT_TRUE(std::isnan(RSquared(x, y, {5, 6}, {0, 0})));
}

TEST(RateCheck, CoarseBeadIsRateIndependentForModestFactorsOnly) {
  absl::StatusOr<v1::SimulationSpec> spec =
      LoadSpecFile(std::string(BPMCAL_SOURCE_DIR) + "/examples/coarse-aerogel/spec.json");
  ASSERT_TRUE(spec.ok()) << spec.status();
  // Shortened: 0.8 mm of compaction, the prefix option halves it to 0.4 mm.
  v1::Scenario* sc = spec->mutable_scenario();
  sc->mutable_compaction()->set_piston_velocity_m_s(0.03);
  sc->clear_stop();
  sc->mutable_stop()->set_max_displacement_m(0.8e-3);
  sc->mutable_outputs()->set_vtk_interval_s(0);
  RateCheckOptions opt;
  opt.factors = {1000, 3, 1};
  opt.prefix_fraction = 0.5;
  absl::StatusOr<RateCheckReport> rep = RunRateCheck(*spec, opt);
  ASSERT_TRUE(rep.ok()) << rep.status();
  ASSERT_EQ(rep->runs.size(), 3u);
  EXPECT_EQ(rep->runs[0].factor, 1.0);
  EXPECT_EQ(rep->runs[0].r2, 1.0);
  const auto& last = rep->runs[0].result.curve(rep->runs[0].result.curve_size() - 1);
  EXPECT_NEAR(last.displacement_m(), 0.4e-3, 1e-6);  // the prefix
  // Factor 3 (0.09 m/s): the same curve to within 1e-3 of R^2; factor 1000 (30 m/s, the piston
  // crosses a particle radius in 10 us) is flagged.
  EXPECT_GT(rep->runs[1].r2, 0.999);
  EXPECT_TRUE(rep->runs[1].within);
  EXPECT_LT(rep->runs[2].r2, 0.9);
  EXPECT_FALSE(rep->runs[2].within);
  EXPECT_EQ(rep->largest_factor, 3.0);
  const std::string text = FormatRateCheck(*rep);
  EXPECT_NE(text.find("only the first 0.5 of the stop rules"), std::string::npos) << text;
  EXPECT_NE(text.find("OUTSIDE"), std::string::npos) << text;
}

}  // namespace
}  // namespace bpmcal
